// Internal to io/: the keys of the memsgins configuration format that map one value onto one
// member, each defined once (section, name, kind, unit conversion, limits, member; the default
// is the member's initial value in io/config.h). The table drives the reader (ReadKeys), the
// writer (WriteKeys) and the test that docs/CONFIG.md lists every key with its default.
// Keys with more to them (paths, the noise block, formats, outages, cross-key rules) are read
// and written by hand in config.cc, beside the table's.
#pragma once

#include <fmt/format.h>

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "config_reader.h"
#include "memsgins/io/config.h"

namespace memsgins::io::internal {

// One word per enum value; the table of an enum is the one mapping between the two.
template <typename E>
struct EnumWord {
  E value;
  const char* word;
};

extern const std::vector<EnumWord<FilterMode>> kFilterModeWords;
extern const std::vector<EnumWord<Discretization>> kDiscretizationWords;
extern const std::vector<EnumWord<RobustLoss>> kRobustLossWords;
extern const std::vector<EnumWord<SmootherInit>> kSmootherInitWords;
extern const std::vector<EnumWord<OutputFormat>> kOutputFormatWords;
extern const std::vector<EnumWord<PositionSource>> kPositionSourceWords;
extern const std::vector<EnumWord<InputFormat>> kInputFormatWords;

template <typename E>
const char* WordOf(const std::vector<EnumWord<E>>& table, E value) {
  for (const EnumWord<E>& w : table) {
    if (w.value == value) return w.word;
  }
  return "?";
}
// The value of a word of the table (the reader has checked it is one of them).
template <typename E>
E ValueOf(const std::vector<EnumWord<E>>& table, const std::string& word) {
  for (const EnumWord<E>& w : table) {
    if (word == w.word) return w.value;
  }
  return table.front().value;
}
template <typename E>
std::vector<std::string> WordsOf(const std::vector<EnumWord<E>>& table) {
  std::vector<std::string> out;
  for (const EnumWord<E>& w : table) out.emplace_back(w.word);
  return out;
}

// An enum member seen through its word.
struct EnumRef {
  std::string (*get)(const ProcessingConfig&);
  void (*set)(ProcessingConfig&, const std::string& word);
  std::vector<std::string> (*words)();
};

// The member a key maps onto.
using MemberRef = std::variant<bool& (*)(ProcessingConfig&), double& (*)(ProcessingConfig&),
                               int& (*)(ProcessingConfig&), Vec3& (*)(ProcessingConfig&), EnumRef>;

struct KeySpec {
  const char* section;  // dotted: "filter", "vehicle.odometer"
  const char* key;
  MemberRef member;
  // File unit -> SI and back (numbers and each component of a vector); null = the same.
  double (*to_si)(double) = nullptr;
  double (*from_si)(double) = nullptr;
  Limits limits = {};         // in the file's unit (numbers, vectors)
  bool allow_scalar = false;  // vectors: one number for all three axes
  long lo = 0, hi = 0;        // integers
};

// Every table key, in the order the writer writes them within each section.
const std::vector<KeySpec>& MemsginsKeys();

// Reads every table key of `section` present in s into config (absent keys keep the member's
// value). s.name() must be `section`.
void ReadKeys(Section& s, ProcessingConfig* config);

// Writes every table key of `section` as "<indent>key: value\n".
void WriteKeys(const ProcessingConfig& config, const std::string& section, int indent,
               fmt::memory_buffer* out);

// A value as written into a configuration file (".inf" for infinity).
std::string NumberText(double x);

}  // namespace memsgins::io::internal
