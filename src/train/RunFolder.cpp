#include "RunFolder.h"

#include <fstream>

namespace winnav::train::detail {
namespace fs = std::filesystem;

void RunFolder::start(const io::Json& config) const {
  fs::create_directories(dir_);
  writeFileAtomically(file("config.json"), config.dump(1) + "\n");
  std::ofstream(file("log.jsonl"), std::ios::trunc);
  std::ofstream(file("sessions.jsonl"), std::ios::trunc);
}

io::Json RunFolder::readConfig(const std::string& hint) const {
  const fs::path f = file("config.json");
  WINNAV_CHECK(fs::exists(f), f.string(), ": missing (", hint, ")");
  return io::readJsonFile(f);
}

void RunFolder::rewriteConfig(const io::Json& config) const {
  writeFileAtomically(file("config.json"), config.dump(1) + "\n");
}

io::Json RunFolder::readLast() const {
  const fs::path f = file("last.json");
  WINNAV_CHECK(fs::exists(f), f.string(), ": missing (nothing to resume: the run never checkpointed)");
  return io::readJsonFile(f);
}

void RunFolder::appendLine(const std::string& name, const io::Json& line) const {
  std::ofstream log(file(name), std::ios::app);
  log << line.dump() << "\n";
}

}  // namespace winnav::train::detail
