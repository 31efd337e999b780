#include "cli/simulation_log.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>


namespace biomorph {

std::string SimulationLog::SidecarPath(const std::string& csv_path) {
  return std::filesystem::path(csv_path).replace_extension(".json").string();
}

SimulationLog::SimulationLog(const std::string& csv_path, const mjModel* m, const mjData* d, const Plant& plant,
                             const HandController* controller)
    : path_(csv_path), plant_(&plant), controller_(controller) {
  (void)m;
  if (SidecarPath(csv_path) == csv_path) {
    throw std::runtime_error("the log " + csv_path + " would be its own .json sidecar: give it another extension");
  }
  try {
    csv_ = std::make_unique<PendingFile>(csv_path);
    json_ = std::make_unique<PendingFile>(SidecarPath(csv_path));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("the log: ") + e.what());
  }
  file_ = ::fdopen(csv_->fd(), "w");
  if (!file_) throw std::runtime_error("cannot write the log " + csv_path + ": " + std::strerror(errno));
  csv_->ReleaseFd();  // the stream owns the descriptor now
  std::fprintf(file_, "time");
  if (controller_) {
    std::fprintf(file_,
                 ",px,py,pz,qw,qx,qy,qz,ref_px,ref_py,ref_pz,ref_qw,ref_qx,ref_qy,ref_qz,"
                 "position_error_mm,orientation_error_deg,iterations,commanded_margin");
  }
  for (int h = 0; h < plant.num_tendons(); ++h) std::fprintf(file_, ",tension:%s", plant.tendon(d, h).name().c_str());
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const char* n = plant.contact(d, j).name().c_str();
    std::fprintf(file_, ",pn:%s,pt:%s,spin:%s,margin_normal:%s,margin_friction:%s,margin_module:%s", n, n, n, n, n,
                 n);
  }
  std::fprintf(file_, "\n");
  bounds_["contacts"] = nlohmann::json::array();
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactConfig& c = plant.contact(d, j).constants->config;
    bounds_["contacts"].push_back({{"name", c.name},
                                   {"fmin", c.fmin},
                                   {"fmax", std::isinf(c.fmax) ? nlohmann::json(nullptr) : nlohmann::json(c.fmax)},
                                   {"friction", c.spring.friction}});
  }
  bounds_["tendons"] = nlohmann::json::array();
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const TendonConfig& t = plant.tendon(d, h).constants->config;
    bounds_["tendons"].push_back({{"name", t.name},
                                  {"tmin", t.tmin},
                                  {"tmax", std::isinf(t.tmax) ? nlohmann::json(nullptr) : nlohmann::json(t.tmax)}});
  }
}

SimulationLog::~SimulationLog() {
  if (file_) std::fclose(file_);  // the pending files remove themselves
}

void SimulationLog::WriteRow(const mjModel* m, const mjData* d, const PlantMonitor& monitor) {
  std::fprintf(file_, "%.6f", d->time);
  if (controller_) {
    const mjtNum* q = d->qpos + m->jnt_qposadr[m->body_jntadr[controller_->update().object_body()]];
    const ControlReport& r = controller_->report();
    const Eigen::Quaterniond qr(r.reference.X_WO.linear());
    const Vec3 pr = r.reference.X_WO.translation();
    std::fprintf(file_, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%d,%.6g",
                 q[0], q[1], q[2], q[3], q[4], q[5], q[6], pr.x(), pr.y(), pr.z(), qr.w(), qr.x(), qr.y(), qr.z(),
                 r.position_error * 1e3, r.orientation_error * 180.0 / M_PI, r.iterations, r.commanded_margin);
  }
  for (int h = 0; h < plant_->num_tendons(); ++h) std::fprintf(file_, ",%.6g", plant_->tendon(d, h).tension());
  for (int j = 0; j < plant_->num_contacts(); ++j) {
    const ContactView c = plant_->contact(d, j);
    const ContactMargins& mg = monitor.contacts()[j];
    std::fprintf(file_, ",%.6g,%.6g,%.6g,%.6g,%.6g,%.6g", c.force()(2), std::hypot(c.force()(0), c.force()(1)), c.force()(5),
                 mg.normal, mg.friction, mg.module);
  }
  std::fprintf(file_, "\n");
  ++rows_;
}

void SimulationLog::Close(const nlohmann::json& info) {
  if (!file_) return;
  const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) throw std::runtime_error("cannot write the log " + path_ + ": " + std::strerror(errno));
  nlohmann::json sidecar = info;
  sidecar["bounds"] = bounds_;
  sidecar["rows"] = rows_;
  const std::string text = sidecar.dump(2) + "\n";
  if (::write(json_->fd(), text.data(), text.size()) != static_cast<ssize_t>(text.size())) {
    throw std::runtime_error("cannot write " + json_->target() + ": " + std::strerror(errno));
  }
  csv_->Commit();
  json_->Commit();
}

}  // namespace biomorph
