// What `biomorph simulate` reports at the end of a run: the controller's warnings grouped by what
// they are about (with when they first happened), the verdict of the run's checks as text, and all
// of it as summary.json (README.md, "Command line").
#pragma once

#include <map>
#include <string>
#include <tuple>

#include <nlohmann/json.hpp>

#include "controller/mujoco/run_checks.h"

namespace biomorph {

// The controller's warnings and failures, one entry per (issue, constraint kind, element): the
// first message in full, when it first happened, how often, and the largest amount by which the
// request missed its bound (infeasible requests). Adding an update allocates only for a new entry.
class WarningLog {
 public:
  void Add(const ControlReport& report);
  struct Entry {
    std::string message;  // the first update's message, whole
    double first_time = 0.0, last_time = 0.0;
    int count = 0;
    double worst_amount = 0.0;  // N: the largest -commanded_margin (infeasible requests)
  };
  // In the order they first happened.
  std::vector<const Entry*> Entries() const;

 private:
  std::map<std::tuple<int, int, int>, Entry> entries_;  // (issue, worst kind, worst index)
};

// "contact_bound: f1_mcp friction (mu p_n - |p_t|) by 0.12 N at t = 1.234 s".
std::string Describe(const CheckKind kind, const Violation& v);

nlohmann::json ToJson(const Violation& v);
// The checks: {"verdict": "pass" | "fail" | "diverged", "failures": [...], "tracking": {...}, "tolerances": {...}}.
nlohmann::json VerdictJson(const RunChecks& checks);
nlohmann::json WarningsJson(const WarningLog& warnings);

}  // namespace biomorph
