// The simulation log: a CSV with one row every N physics steps (time, object pose and reference,
// tracking error, optimizer iterations and commanded margin, every tendon tension, every contact's
// force components and bound margins), and a JSON sidecar with the bounds and the run's settings.
// Both are written under unique hidden temporary names (PendingFile) and renamed by Close(): a
// file under the final name is complete, and a log never closed leaves nothing behind.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include "controller/mujoco/hand_controller.h"
#include "controller/mujoco/plant_monitor.h"
#include "plugin/mujoco/plant.h"
#include "render/pending_file.h"

namespace biomorph {

class SimulationLog {
 public:
  // The JSON sidecar of a CSV log: its path with the extension .json.
  static std::string SidecarPath(const std::string& csv_path);
  // Throws std::runtime_error naming the path if it cannot be created.
  SimulationLog(const std::string& csv_path, const mjModel* m, const mjData* d, const Plant& plant,
                const HandController* controller);
  ~SimulationLog();
  SimulationLog(const SimulationLog&) = delete;
  SimulationLog& operator=(const SimulationLog&) = delete;

  void WriteRow(const mjModel* m, const mjData* d, const PlantMonitor& monitor);
  // Writes the sidecar (SidecarPath) with `info` and renames both onto their final names.
  void Close(const nlohmann::json& info);
  long rows() const { return rows_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<PendingFile> csv_, json_;
  std::FILE* file_ = nullptr;  // writes csv_'s descriptor
  const Plant* plant_;
  const HandController* controller_;
  long rows_ = 0;
  nlohmann::json bounds_;
};

}  // namespace biomorph
