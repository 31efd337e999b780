// The verdicts of `biomorph simulate` and `biomorph analyze`: a passing run, each kind of failure
// with its exit code, and summary.json, each checked against what the run's own log (or the
// analysis table) shows, recomputed here. Failures are made with --set on the default hand, so the
// tests also show --set taking effect.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace biomorph::cli_test {
namespace {

nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(ReadFile(path)); }

// A short run of the default hand without video or plots into a fresh folder; `extra` adds options.
struct HandRun {
  std::string out;
  CliRun run;
  nlohmann::json summary;
};
HandRun SimulateHand(const std::string& extra, double duration = 0.1, const std::string& model = Model("hand3.xml")) {
  HandRun h;
  h.out = MakeTempDir();
  h.run = RunCli("simulate '" + model + "' --duration " + std::to_string(duration) +
                 " --video none --no-plots --quiet --log-every 1 --out '" + h.out + "' " + extra);
  if (Exists(h.out + "/summary.json")) h.summary = ReadJson(h.out + "/summary.json");
  return h;
}

const nlohmann::json* Failure(const nlohmann::json& summary, const std::string& check) {
  for (const auto& f : summary["failures"]) {
    if (f["check"] == check) return &f;
  }
  return nullptr;
}

TEST(SimulateVerdict, APassingRunExitsZeroAndItsSummaryAgreesWithItsLog) {
  const HandRun h = SimulateHand("--set controller.start=0 --set controller.duration=0.4", 0.12);
  ASSERT_EQ(h.run.code, 0) << h.run.out;
  EXPECT_NE(h.run.out.find("verdict: PASS"), std::string::npos) << h.run.out;
  const nlohmann::json& s = h.summary;
  EXPECT_EQ(s["verdict"], "pass");
  EXPECT_EQ(s["exit_code"], 0);
  EXPECT_TRUE(s["failures"].empty());
  // The tracking figures from the logged errors (a row after every step, so every update's report).
  const Log log = ReadLog(h.out + "/log.csv");
  double peak = 0.0, peak_deg = 0.0;
  for (size_t k = 0; k < log.rows.size(); ++k) {
    peak = std::max(peak, log.at(k, "position_error_mm") * 1e-3);
    peak_deg = std::max(peak_deg, log.at(k, "orientation_error_deg"));
  }
  ASSERT_GT(peak, 0.0) << "the reference moves from t = 0";
  // (the log prints six significant digits)
  EXPECT_NEAR(s["tracking"]["peak_position_error"].get<double>(), peak, 1e-5 * peak);
  EXPECT_NEAR(s["tracking"]["peak_orientation_error"].get<double>() * 180.0 / M_PI, peak_deg, 1e-5 * peak_deg);
  EXPECT_LE(s["tracking"]["rms_position_error"].get<double>(), peak);
  EXPECT_GT(s["tracking"]["rms_position_error"].get<double>(), 0.0);
  // Defaults of the tolerances (README.md, the controller's settings).
  EXPECT_DOUBLE_EQ(s["tolerances"]["max_position_error"].get<double>(), 1e-3);
  EXPECT_NEAR(s["tolerances"]["max_orientation_error"].get<double>(), 2.0 * M_PI / 180.0, 1e-15);
  EXPECT_GT(s["margins"]["contact"]["value"].get<double>(), 0.0);
  EXPECT_EQ(s["outputs"]["log"], h.out + "/log.csv");
  // The reference is the start pose from the first row on (not zero before the first command).
  EXPECT_DOUBLE_EQ(log.at(0, "ref_pz"), log.at(0, "pz"));
  EXPECT_DOUBLE_EQ(log.at(0, "ref_qw"), log.at(0, "qw"));
}

TEST(SimulateVerdict, AContactBoundViolatedFromTheStartNamesTheContactTheBoundAndTheAmount) {
  const HandRun h = SimulateHand("--set f1_mcp.fmax=5", 0.02);
  ASSERT_EQ(h.run.code, 1) << h.run.out;
  EXPECT_NE(h.run.out.find("verdict: FAIL"), std::string::npos) << h.run.out;
  EXPECT_EQ(h.summary["verdict"], "fail");
  const nlohmann::json* f = Failure(h.summary, "contact_bound");
  ASSERT_NE(f, nullptr) << h.summary.dump(2);
  EXPECT_EQ((*f)["first"]["element"], "f1_mcp");
  EXPECT_EQ((*f)["first"]["time"].get<double>(), 0.0);
  EXPECT_NE((*f)["first"]["bound"].get<std::string>().find("module"), std::string::npos);
  // |p| - f_max from the first logged row.
  const Log log = ReadLog(h.out + "/log.csv");
  const double module = std::hypot(log.at(0, "pn:f1_mcp"), log.at(0, "pt:f1_mcp"));  // six digits
  ASSERT_GT(module, 5.0);
  EXPECT_NEAR((*f)["first"]["amount"].get<double>(), module - 5.0, 1e-5 * module);
  EXPECT_GE((*f)["worst"]["amount"].get<double>(), (*f)["first"]["amount"].get<double>());
  EXPECT_EQ(h.summary["failures"][0]["check"], "contact_bound") << "the earliest failure comes first";
  // Every output is kept for a failed run.
  EXPECT_TRUE(Exists(h.out + "/log.csv"));
  EXPECT_TRUE(Exists(h.out + "/log.json"));
}

TEST(SimulateVerdict, ATendonBoundViolatedIsATendonBoundFailureWithTheLoggedExcess) {
  const HandRun h = SimulateHand("--set f1_pip_flexor.tmin=0 --set f1_pip_flexor.tmax=0.5", 0.02);
  ASSERT_EQ(h.run.code, 1) << h.run.out;
  const nlohmann::json* f = Failure(h.summary, "tendon_bound");
  ASSERT_NE(f, nullptr) << h.summary.dump(2);
  EXPECT_EQ((*f)["first"]["element"], "f1_pip_flexor");
  EXPECT_NE((*f)["first"]["bound"].get<std::string>().find("upper"), std::string::npos);
  const Log log = ReadLog(h.out + "/log.csv");
  const double tension = log.at(0, "tension:f1_pip_flexor");  // six digits
  ASSERT_GT(tension, 0.5);
  EXPECT_NEAR((*f)["first"]["amount"].get<double>(), tension - 0.5, 1e-5 * tension);
  EXPECT_EQ((*f)["first"]["unit"], "N");
}

TEST(SimulateVerdict, TrackingBeyondItsToleranceFailsAtTheFirstUpdateBeyondIt) {
  const double tolerance = 2e-6;  // m
  const HandRun h = SimulateHand("--set controller.start=0 --set controller.duration=0.4 --set controller.max_position_error=" +
                                     std::to_string(tolerance),
                                 0.12);
  ASSERT_EQ(h.run.code, 1) << h.run.out;
  const nlohmann::json* f = Failure(h.summary, "tracking");
  ASSERT_NE(f, nullptr) << h.summary.dump(2);
  const Log log = ReadLog(h.out + "/log.csv");
  // The first logged row whose error exceeds the tolerance is the first violation.
  double first = -1.0;
  for (size_t k = 0; k < log.rows.size() && first < 0.0; ++k) {
    if (log.at(k, "position_error_mm") * 1e-3 > tolerance) first = log.at(k, "time");
  }
  ASSERT_GE(first, 0.0);
  EXPECT_LE((*f)["first"]["time"].get<double>(), first + 1e-9);
  EXPECT_EQ((*f)["first"]["element"], "object");
  EXPECT_NEAR((*f)["worst"]["amount"].get<double>() + tolerance, h.summary["tracking"]["peak_position_error"].get<double>(),
              1e-12);
}

TEST(SimulateVerdict, ASlippingContactFailsUnlessTheControllerElementAllowsIt) {
  const std::string slip = "--set f1_tip.slip=true --set f1_tip.friction=0.02";
  const HandRun h = SimulateHand(slip, 0.05);
  ASSERT_EQ(h.run.code, 1) << h.run.out;
  const nlohmann::json* f = Failure(h.summary, "slip");
  ASSERT_NE(f, nullptr) << h.summary.dump(2);
  EXPECT_EQ((*f)["first"]["element"], "f1_tip");
  const HandRun allowed = SimulateHand(slip + " --set controller.allow_slip=f1_tip", 0.05);
  EXPECT_EQ(Failure(allowed.summary, "slip"), nullptr) << allowed.summary.dump(2);
  const CliRun unknown = RunCli("simulate '" + Model("hand3.xml") + "' --duration 0.01 --video none --no-plots --quiet "
                                "--out '" + MakeTempDir() + "' --set controller.allow_slip=f9_tip");
  EXPECT_EQ(unknown.code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("allow_slip"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("f9_tip"), std::string::npos) << unknown.out;
}

TEST(SimulateVerdict, AnOpenContactIsASeparationUnlessTheControllerElementAllowsIt) {
  // f1_tip unilateral with a tensile normal preload: its spring pulls from the start, so it opens.
  const std::string open = "--set f1_tip.unilateral=true --set f1_tip.preload=0,0,-5,0";
  const HandRun h = SimulateHand(open, 0.02);
  ASSERT_EQ(h.run.code, 1) << h.run.out;
  const nlohmann::json* f = Failure(h.summary, "separation");
  ASSERT_NE(f, nullptr) << h.summary.dump(2);
  EXPECT_EQ((*f)["first"]["element"], "f1_tip");
  EXPECT_EQ((*f)["first"]["time"].get<double>(), 0.0);
  EXPECT_EQ((*f)["first"]["unit"], "m");
  EXPECT_EQ(h.summary["failures"][0]["check"], "separation") << "the earliest failure comes first";
  EXPECT_GT(h.summary["margins"]["separated_steps"].get<int>(), 0);
  const HandRun allowed = SimulateHand(open + " --set controller.allow_separation=all", 0.02);
  EXPECT_EQ(Failure(allowed.summary, "separation"), nullptr) << allowed.summary.dump(2);
}

// The plugin's springs are explicit: a 250x larger timestep diverges. The run says where, exits 1
// with the verdict "diverged", and keeps its log, video and summary up to the divergence.
TEST(SimulateVerdict, ADivergedRunKeepsEveryOutputUpToItAndSaysWhere) {
  const std::string dir = MakeTempDir();
  std::string xml = ReadFile(Model("sphere_plane.xml"));
  const size_t at = xml.find("timestep=\"");
  ASSERT_NE(at, std::string::npos);
  xml.replace(at, xml.find('"', at + 10) - at + 1, "timestep=\"0.05\"");
  // Explicit springs: the implicit ones hold the ball at 0.05 s (plugin/README.md, "Integration").
  const std::string stiffness = "<config key=\"stiffness\" value=\"1e4,0.1\"/>";
  ASSERT_NE(xml.find(stiffness), std::string::npos);
  xml.insert(xml.find(stiffness) + stiffness.size(), "<config key=\"integration\" value=\"explicit\"/>");
  const std::string model = Write(dir + "/diverging.xml", xml);
  const CliRun run = RunCli("simulate '" + model + "' --duration 5 --fps 20 --width 64 --height 48 --quiet "
                            "--out '" + dir + "/out'");
  EXPECT_EQ(run.code, 1) << run.out;
  EXPECT_NE(run.out.find("verdict: DIVERGED"), std::string::npos) << run.out;
  const nlohmann::json summary = ReadJson(dir + "/out/summary.json");
  EXPECT_EQ(summary["verdict"], "diverged");
  const nlohmann::json* f = Failure(summary, "diverged");
  ASSERT_NE(f, nullptr) << summary.dump(2);
  const nlohmann::json info = ReadJson(dir + "/out/log.json");
  EXPECT_DOUBLE_EQ((*f)["first"]["time"].get<double>(), info["diverged_at"].get<double>());
  EXPECT_LT(info["diverged_at"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(summary["duration"].get<double>(), info["diverged_at"].get<double>());
  EXPECT_TRUE(Exists(dir + "/out/video.mp4"));
  EXPECT_TRUE(Exists(dir + "/out/log.csv"));
  EXPECT_TRUE(Exists(dir + "/out/plots/contact_forces.png")) << "the plots of the log up to the divergence";
  EXPECT_EQ(summary["outputs"]["plots"], dir + "/out/plots");
}

TEST(SimulateVerdict, AStalePreloadIsAWarningNamingTheContact) {
  // f1_tip's stored normal preload raised by 2 N: the controller's first request no longer matches.
  const CliRun pre = RunCli("analyze '" + Model("hand3.xml") + "' --preload");
  ASSERT_EQ(pre.code, 0) << pre.out;
  const nlohmann::json preload = nlohmann::json::parse(pre.out);
  std::vector<double> tip = preload["contacts"]["f1_tip"].get<std::vector<double>>();
  tip[2] += 2.0;
  std::string value;
  for (double x : tip) value += (value.empty() ? "" : ",") + std::to_string(x);
  const CliRun stale = RunCli("analyze '" + Model("hand3.xml") + "' --json --set f1_tip.preload=" + value);
  EXPECT_NE(stale.out.find("warning: "), std::string::npos) << stale.out;
  EXPECT_NE(stale.out.find("most at f1_tip"), std::string::npos) << stale.out;
  const CliRun fresh = RunCli("analyze '" + Model("hand3.xml") + "' --json");
  EXPECT_EQ(fresh.out.find("warning: "), std::string::npos) << fresh.out;
}

// The smallest of every margin the table shows, recomputed from the JSON table.
double SmallestTableMargin(const nlohmann::json& out, std::string* where) {
  double smallest = std::numeric_limits<double>::infinity();
  auto consider = [&](const nlohmann::json& v, const std::string& name) {
    if (!v.is_null() && v.get<double>() < smallest) smallest = v.get<double>(), *where = name;
  };
  for (const auto& c : out["contacts"]) {
    for (const char* k : {"margin_normal", "margin_friction", "margin_module"}) consider(c[k], c["name"]);
  }
  for (const auto& t : out["tendons"]) {
    for (const char* k : {"margin_lower", "margin_upper"}) consider(t[k], t["name"]);
  }
  return smallest;
}

TEST(AnalyzeVerdict, FeasibleAndInfeasibleRequestsHaveTheirExitCodesAndNameTheSmallestMargin) {
  const CliRun feasible = RunCli("analyze '" + Model("hand3.xml") + "' --json");
  ASSERT_EQ(feasible.code, 0) << feasible.out;
  const nlohmann::json ok = nlohmann::json::parse(feasible.out);
  std::string where;
  EXPECT_TRUE(ok["feasible"].get<bool>());
  EXPECT_DOUBLE_EQ(ok["smallest_margin"]["value"].get<double>(), SmallestTableMargin(ok, &where));
  EXPECT_NE(ok["smallest_margin"]["where"].get<std::string>().find(where), std::string::npos) << ok["smallest_margin"];

  const CliRun infeasible = RunCli("analyze '" + Model("hand3.xml") + "' --json --set f1_mcp.fmax=5");
  EXPECT_EQ(infeasible.code, 1) << infeasible.out;
  const nlohmann::json bad = nlohmann::json::parse(infeasible.out.substr(infeasible.out.find('{')));
  EXPECT_FALSE(bad["feasible"].get<bool>());
  EXPECT_EQ(bad["verdict"], "infeasible");
  const double smallest = SmallestTableMargin(bad, &where);
  EXPECT_LT(smallest, 0.0);
  EXPECT_DOUBLE_EQ(bad["smallest_margin"]["value"].get<double>(), smallest);
  EXPECT_NE(bad["smallest_margin"]["where"].get<std::string>().find(where), std::string::npos) << bad["smallest_margin"];

  const CliRun text = RunCli("analyze '" + Model("hand3.xml") + "' --set f1_mcp.fmax=5");
  EXPECT_EQ(text.code, 1);
  EXPECT_NE(text.out.find("INFEASIBLE: smallest margin"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find(where), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("mu p_n - |p_t|"), std::string::npos) << "names the table's friction measure";
  EXPECT_NE(text.out.find("sqrt(1 + mu^2)"), std::string::npos) << "and the optimizer's";
}

TEST(SetOption, AnUnknownElementOrAMalformedOverrideIsAUsageError) {
  const std::string out = MakeTempDir();
  CliRun run = RunCli("analyze '" + Model("hand3.xml") + "' --set f9_tip.friction=1");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("\"f9_tip\" is no biomorph plugin instance"), std::string::npos) << run.out;
  run = RunCli("simulate '" + Model("hand3.xml") + "' --quiet --out '" + out + "' --set friction=1");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("ELEMENT.KEY=VALUE"), std::string::npos) << run.out;
  run = RunCli("simulate '" + Model("hand3.xml") + "' --quiet --out '" + out + "' --set controller.kp=-1");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("kp"), std::string::npos) << run.out;
  EXPECT_FALSE(Exists(out + "/summary.json")) << "nothing is written for a run that cannot start";
}

TEST(SimulateOutputs, ARunShorterThanOneFrameKeepsItsLogAndSummary) {
  const std::string out = MakeTempDir();
  const CliRun run = RunCli("simulate '" + Model("sphere_plane.xml") + "' --duration 0.01 --fps 30 --width 64 "
                            "--height 48 --no-plots --quiet --out '" + out + "'");
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_TRUE(Exists(out + "/log.csv"));
  EXPECT_TRUE(Exists(out + "/summary.json"));
  EXPECT_EQ(ReadJson(out + "/summary.json")["verdict"], "pass");
  // 0.01 s at 30 fps rounds to no frame: the video holds the first one.
  const std::string frames = Capture("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                     "stream=nb_read_frames -of default=noprint_wrappers=1 '" + out + "/video.mp4'");
  EXPECT_NE(frames.find("nb_read_frames=1"), std::string::npos) << frames;
}

TEST(SimulateOutputs, LogEveryZeroIsAUsageError) {
  const CliRun run = RunCli("simulate '" + Model("sphere_plane.xml") + "' --log-every 0 --quiet --out '" +
                            MakeTempDir() + "'");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("--log-every"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace biomorph::cli_test
