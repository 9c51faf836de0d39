// The table of configuration keys (src/io/config_keys.h) against what it drives:
//  - docs/CONFIG.md's example lists every table key in its section, with the default (the
//    member's initial value in io/config.h; numbers as printed there, within 0.5 %);
//  - every key is read and written back: a value off its default survives SaveConfig and
//    LoadConfig, and a value outside the key's limits is refused naming the key;
//  - each enum's words are distinct and map back onto their values.
#include "../src/io/config_keys.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>

#include "io/io_test_util.h"
#include "memsgins/error.h"
#include "memsgins/io/config.h"

namespace memsgins::io::internal {
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

// The first ```yaml block of docs/CONFIG.md (the memsgins format), lines with "..." left out.
std::string DocumentedExample() {
  const std::string doc = ReadText(std::string(MEMSGINS_SOURCE_DIR) + "/docs/CONFIG.md");
  const size_t begin = doc.find("```yaml\n");
  const size_t end = doc.find("```", begin + 8);
  std::string yaml;
  for (size_t pos = begin + 8; pos < end;) {
    const size_t nl = doc.find('\n', pos);
    const std::string line = doc.substr(pos, nl - pos + 1);
    if (line.find("...") == std::string::npos) yaml += line;
    pos = nl + 1;
  }
  return yaml;
}

// The map of a dotted section (reset, not assignment: assigning a YAML::Node writes into the
// node it refers to).
YAML::Node At(const YAML::Node& root, const std::string& section) {
  YAML::Node n = YAML::Clone(root);
  std::stringstream parts(section);
  std::string part;
  while (std::getline(parts, part, '.')) {
    const YAML::Node& cn = n;
    n.reset(cn[part]);
  }
  return n;
}

bool Near(double documented, double value) {
  if (std::isinf(documented) || std::isinf(value)) return documented == value;
  return std::abs(documented - value) <= 5e-3 * std::max(std::abs(value), 1e-300);
}

// The value of key k in c, as text in the file's unit (the writer's form).
std::string Text(const ProcessingConfig& c, const KeySpec& k) {
  fmt::memory_buffer b;
  WriteKeys(c, k.section, 0, &b);
  const std::string all(b.data(), b.size());
  const std::string head = std::string(k.key) + ": ";
  size_t pos = 0;
  while (pos < all.size()) {
    const size_t nl = all.find('\n', pos);
    const std::string line = all.substr(pos, nl - pos);
    if (line.rfind(head, 0) == 0) return line.substr(head.size());
    pos = nl + 1;
  }
  return "";
}

TEST(ConfigKeysTest, DocumentedWithTheirDefaults) {
  const YAML::Node doc = YAML::Load(DocumentedExample());
  const ProcessingConfig defaults;
  ASSERT_FALSE(MemsginsKeys().empty());
  for (const KeySpec& k : MemsginsKeys()) {
    SCOPED_TRACE(std::string(k.section) + "." + k.key);
    const YAML::Node section = At(doc, k.section);
    const YAML::Node documented = section[k.key];
    ASSERT_TRUE(documented.IsDefined()) << "docs/CONFIG.md does not list the key";
    const YAML::Node expected = YAML::Load(Text(defaults, k));
    if (expected.IsSequence()) {
      ASSERT_TRUE(documented.IsSequence() || documented.IsScalar());
      for (int i = 0; i < 3; ++i) {
        const double d = documented.IsSequence() ? documented[i].as<double>() : documented.as<double>();
        EXPECT_TRUE(Near(d, expected[i].as<double>()))
            << "documented " << d << ", default " << expected[i].as<double>();
      }
    } else if (std::holds_alternative<double& (*)(ProcessingConfig&)>(k.member)) {
      EXPECT_TRUE(Near(documented.as<double>(), expected.as<double>()))
          << "documented " << documented.as<std::string>() << ", default "
          << expected.as<std::string>();
    } else {
      EXPECT_EQ(documented.as<std::string>(), expected.as<std::string>());
    }
  }
}

TEST(ConfigKeysTest, KeysAreUniquePerSection) {
  std::set<std::string> seen;
  for (const KeySpec& k : MemsginsKeys()) {
    EXPECT_TRUE(seen.insert(std::string(k.section) + "." + k.key).second) << k.key;
  }
}

// The mandatory keys only, with empty data files in dir.
std::string MinimalConfig(const TempDir& dir) {
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("gnss.txt"), "");
  return "memsgins: 1\ninput:\n  imu_path: imu.txt\n  imu_rate_hz: 100\n  gnss_path: gnss.txt\n"
         "output:\n  dir: out\nimu_noise:\n  arw_deg_per_sqrt_h: 0.2\n  vrw_mps_per_sqrt_h: 0.1\n"
         "  gyro_bias_std_deg_per_h: 5\n  accel_bias_std_mgal: 50\n  corr_time_h: 1\n";
}

// Every table key set off its default is written and read back to the same value.
TEST(ConfigKeysTest, EveryKeyRoundTrips) {
  TempDir dir;
  const std::string base = MinimalConfig(dir);
  WriteText(dir.File("base.yaml"), base);
  ProcessingConfig c = LoadConfig(dir.File("base.yaml"));
  const ProcessingConfig defaults = c;
  // Each member moved to another valid value: booleans flipped, enums to their last word,
  // numbers and vectors to a value inside the limits.
  for (const KeySpec& k : MemsginsKeys()) {
    std::visit(
        [&](auto ref) {
          using R = decltype(ref);
          if constexpr (std::is_same_v<R, bool& (*)(ProcessingConfig&)>) {
            ref(c) = !ref(c);
          } else if constexpr (std::is_same_v<R, double& (*)(ProcessingConfig&)>) {
            const double file = k.limits.hi < 1.0 ? 0.5 * k.limits.hi : 0.75;
            ref(c) = k.to_si ? k.to_si(file) : file;
          } else if constexpr (std::is_same_v<R, int& (*)(ProcessingConfig&)>) {
            ref(c) = static_cast<int>(k.lo + 1);
          } else if constexpr (std::is_same_v<R, Vec3& (*)(ProcessingConfig&)>) {
            const Vec3 file(0.25, 0.5, 0.75);
            ref(c) = k.to_si ? Vec3(k.to_si(file.x()), k.to_si(file.y()), k.to_si(file.z())) : file;
          } else {
            ref.set(c, ref.words().back() == ref.get(c) ? ref.words().front() : ref.words().back());
          }
        },
        k.member);
  }
  c.end_time_s = 1.0;  // > start_s = 0.75
  c.vehicle.odometer.use = false;  // needs wheel-speed columns
  SaveConfig(c, dir.File("saved.yaml"));
  const ProcessingConfig back = LoadConfig(dir.File("saved.yaml"));
  for (const KeySpec& k : MemsginsKeys()) {
    SCOPED_TRACE(std::string(k.section) + "." + k.key);
    const YAML::Node a = YAML::Load(Text(back, k)), b = YAML::Load(Text(c, k));
    if (a.IsSequence()) {
      for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(a[i].as<double>(), b[i].as<double>());
    } else {
      EXPECT_EQ(a.as<std::string>() == b.as<std::string>() ||
                    std::abs(a.as<double>() - b.as<double>()) <= 1e-15 * std::abs(b.as<double>()),
                true)
          << a.as<std::string>() << " vs " << b.as<std::string>();
    }
    if (std::string(k.key) != "use") EXPECT_NE(Text(back, k), Text(defaults, k));
  }
}

// A value outside a key's limits is refused with the file, the line and the key.
TEST(ConfigKeysTest, OutOfLimitsNamesTheKey) {
  TempDir dir;
  const std::string base = MinimalConfig(dir);
  int checked = 0;
  for (const KeySpec& k : MemsginsKeys()) {
    if (!std::holds_alternative<double& (*)(ProcessingConfig&)>(k.member) ||
        !(k.limits.lo > -1e300)) {
      continue;
    }
    std::string yaml = base;
    std::string section = k.section;
    const bool nested = section.find('.') != std::string::npos;
    if (nested) {
      yaml += section.substr(0, section.find('.')) + ":\n  " + section.substr(section.find('.') + 1) +
              ":\n    ";
    } else {
      yaml += section + ":\n  ";
    }
    yaml += std::string(k.key) + ": " + std::to_string(k.limits.lo - 1.0) + "\n";
    WriteText(dir.File("bad.yaml"), yaml);
    try {
      LoadConfig(dir.File("bad.yaml"));
      ADD_FAILURE() << k.key << " accepted " << k.limits.lo - 1.0;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(k.key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
    }
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

template <typename E>
void ExpectBijective(const std::vector<EnumWord<E>>& table) {
  std::set<std::string> words;
  for (const EnumWord<E>& w : table) {
    EXPECT_TRUE(words.insert(w.word).second) << w.word;
    EXPECT_EQ(ValueOf(table, w.word), w.value);
    EXPECT_STREQ(WordOf(table, w.value), w.word);
  }
}

TEST(ConfigKeysTest, EnumWordsMapBothWays) {
  ExpectBijective(kFilterModeWords);
  ExpectBijective(kDiscretizationWords);
  ExpectBijective(kRobustLossWords);
  ExpectBijective(kSmootherInitWords);
  ExpectBijective(kOutputFormatWords);
  ExpectBijective(kPositionSourceWords);
  ExpectBijective(kInputFormatWords);
  EXPECT_STREQ(ToString(FilterMode::kInsOnly), "ins_only");
  EXPECT_STREQ(ToString(OutputFormat::kSbet), "sbet");
}

}  // namespace
}  // namespace memsgins::io::internal
