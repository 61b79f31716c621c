#include "app/studio/script.h"

#include <map>
#include <sstream>

#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::studio {
namespace {

struct Arity {
  int min_args, max_args;
};

const std::map<std::string, Arity>& Verbs() {
  static const std::map<std::string, Arity> v = {
      {"load", {1, 1}},         {"now", {1, 1}},          {"history", {1, 1}},    {"set", {2, 2}},
      {"predict", {0, 0}},      {"wait", {0, 0}},         {"cancel", {0, 0}},     {"retransition", {0, 1}},
      {"chain", {2, 2}},        {"select", {1, 1}},       {"show_all", {1, 1}},   {"compare", {1, 1}},
      {"seek", {1, 1}},         {"play", {0, 0}},         {"pause", {0, 0}},      {"frames", {1, 1}},
      {"export_glb", {1, 2}},   {"export_bvh", {1, 1}},   {"screenshot", {1, 1}}, {"filmstrip", {1, 1}},
      {"save", {1, 1}},         {"open", {1, 1}},         {"expect_samples", {1, 1}},
      {"expect_state", {1, 1}}, {"quit", {0, 0}},   {"place", {2, 2}}};
  return v;
}

}  // namespace

std::vector<ScriptCommand> ParseScript(const std::string& text, const std::string& source) {
  std::vector<ScriptCommand> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    ScriptCommand c;
    c.line = n;
    if (!(words >> c.verb)) continue;
    for (std::string w; words >> w;) c.args.push_back(w);
    const auto it = Verbs().find(c.verb);
    if (it == Verbs().end()) throw motion::Error(source + ":" + std::to_string(n) + ": unknown command '" + c.verb + "'");
    const int k = static_cast<int>(c.args.size());
    if (k < it->second.min_args || k > it->second.max_args)
      throw motion::Error(source + ":" + std::to_string(n) + ": '" + c.verb + "' takes " +
                          (it->second.min_args == it->second.max_args
                               ? std::to_string(it->second.min_args)
                               : std::to_string(it->second.min_args) + "-" + std::to_string(it->second.max_args)) +
                          " argument(s), got " + std::to_string(k));
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ScriptCommand> ReadScriptFile(const std::string& path) { return ParseScript(motion::ReadFileBytes(path), path); }

}  // namespace ainb::studio
