// libFuzzer target: the YAML workflow loader and validator (workflows/config.h). The input
// is the YAML text; after a NUL byte, further NUL-separated pieces are --set overrides
// ("key.path=value"). Every problem must be reported as one line per problem, each naming
// the file and line ("wf.yaml:N: ...") or the override ("--set: ...").
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "workflows/config.h"

namespace {

void check_lines(const std::string& msg) {
  if (msg.empty()) arbor::fuzz::finding("empty workflow error");
  std::stringstream ss(msg);
  for (std::string line; std::getline(ss, line);) {
    if (line.rfind("wf.yaml", 0) != 0 && line.rfind("--set: ", 0) != 0)
      arbor::fuzz::finding("workflow error line names neither the file nor --set: " + line);
    if (line.find('\r') != std::string::npos) arbor::fuzz::finding("carriage return in: " + line);
  }
  if (msg.back() == '\n') arbor::fuzz::finding("workflow error ends with an empty line");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    const size_t nul = all.find('\0', start);
    parts.push_back(all.substr(start, nul == std::string::npos ? std::string::npos : nul - start));
    if (nul == std::string::npos) break;
    start = nul + 1;
  }
  const std::string yaml = parts.front();
  const std::vector<std::string> sets(parts.begin() + 1, parts.end());
  try {
    const nlohmann::json cfg =
        arbor::load_workflow_text(yaml, "/nonexistent-base", "wf.yaml", sets);
    for (const arbor::KeySpec& k : arbor::workflow_schema())
      if (!cfg.contains(nlohmann::json::json_pointer("/" + [&] {
            std::string p = k.path;
            for (char& c : p)
              if (c == '.') c = '/';
            return p;
          }())))
        arbor::fuzz::finding("resolved configuration lacks key " + k.path);
    (void)cfg.dump();
  } catch (const arbor::InvalidInput& e) {
    check_lines(e.what());
  } catch (const std::exception& e) {
    arbor::fuzz::finding(std::string("foreign exception (not an arbormesh error): ") + e.what());
  } catch (...) {
    arbor::fuzz::finding("exception of unknown type");
  }
  return 0;
}
