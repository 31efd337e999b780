// What the tests of the `biomorph` program share: running it (its exit code and its output), scratch
// folders, files, and the log it writes (BIOMORPH_CLI, BIOMORPH_MODEL_DIR come from CMake).
#pragma once

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace biomorph::cli_test {

struct CliRun {
  int code;
  std::string out;  // stdout and stderr
};

// The output of a shell command (the tests' own commands: never user input); *status its exit code.
inline std::string Capture(const std::string& command, int* status = nullptr) {
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[65536];
  while (size_t n = fread(buffer, 1, sizeof(buffer), pipe)) out.append(buffer, n);
  const int code = pclose(pipe);
  if (status) *status = WIFEXITED(code) ? WEXITSTATUS(code) : -1;
  return out;
}

// `biomorph ARGS` with `env` (e.g. "PATH=/nonexistent") before it; standard error joined to the output.
inline CliRun RunCli(const std::string& args, const std::string& env = "") {
  int code = 0;
  const std::string out = Capture(env + " '" + std::string(BIOMORPH_CLI) + "' " + args + " 2>&1", &code);
  return {code, out};
}

inline std::string Model(const std::string& name) { return std::string(BIOMORPH_MODEL_DIR) + "/" + name; }

inline std::string MakeTempDir() {
  char pattern[] = "/tmp/biomorph_cli_XXXXXX";
  return mkdtemp(pattern);
}

inline bool Exists(const std::string& path) {
  struct stat s;
  return stat(path.c_str(), &s) == 0;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::string Write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// The simulation log (log.csv): its header and its rows of numbers.
struct Log {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::map<std::string, int> column;
  double at(size_t row, const std::string& name) const { return rows.at(row).at(column.at(name)); }
};

inline Log ReadLog(const std::string& csv) {
  Log log;
  std::ifstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::stringstream names(line);
  while (std::getline(names, cell, ',')) {
    log.column[cell] = static_cast<int>(log.header.size());
    log.header.push_back(cell);
  }
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream values(line);
    while (std::getline(values, cell, ',')) row.push_back(std::stod(cell));
    EXPECT_EQ(row.size(), log.header.size()) << line;
    log.rows.push_back(row);
  }
  return log;
}

// The names of the model's instances of `plugin`, in model order, from the MJCF text.
inline std::vector<std::string> InstanceNames(const std::string& xml, const std::string& plugin) {
  std::vector<std::string> names;
  const size_t begin = xml.find("<plugin plugin=\"" + plugin + "\">");
  const size_t end = xml.find("</plugin>", begin);
  const std::regex instance(R"re(<instance name="([^"]+)")re");
  const std::string section = xml.substr(begin, end - begin);
  for (std::sregex_iterator it(section.begin(), section.end(), instance), last; it != last; ++it) {
    names.push_back((*it)[1]);
  }
  return names;
}

}  // namespace biomorph::cli_test
