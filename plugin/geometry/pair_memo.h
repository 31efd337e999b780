// A pure function's last two results, keyed by everything it reads (the key's operator==, which
// the users define bitwise, so that a hit is exactly what a new evaluation would return). The older
// entry is replaced first: a contact's evaluation keeps both its start and end points while RK4's
// stages alternate between them. GeometryMemo (surfaces/geometry_memo.h) and MontanaMemo
// (kinematics/montana_memo.h) are its two keys.
#pragma once

namespace biomorph {

template <typename Key, typename Value>
class PairMemo {
 public:
  // The value remembered for key, else compute(&value) into the older entry. A compute that throws
  // leaves both entries as they were. The reference stays valid until the next Get.
  template <typename Compute>
  const Value& Get(const Key& key, Compute&& compute) {
    for (const Entry& entry : entries_) {
      if (entry.filled && entry.key == key) return entry.value;
    }
    Value value;
    compute(&value);
    Entry& entry = entries_[next_];
    entry.value = value;
    entry.key = key;
    entry.filled = true;
    next_ = 1 - next_;
    ++evaluations_;
    return entry.value;
  }

  // How many values Get has computed (its misses).
  long evaluations() const { return evaluations_; }

 private:
  struct Entry {
    bool filled = false;
    Key key;
    Value value;
  };
  Entry entries_[2];
  int next_ = 0;
  long evaluations_ = 0;
};

}  // namespace biomorph
