#include "memsgins/imu/imu_source.h"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

namespace memsgins::imu {
namespace {

ImuSeries MakeSeries(size_t n) {
  ImuSeries s(n);
  for (size_t k = 0; k < n; ++k) {
    s[k].t_s = 100.0 + 0.01 * static_cast<double>(k);
    s[k].dtheta_rad = Vec3(1e-6 * k, -2e-6 * k, 3e-7);
    s[k].dv_mps = Vec3(0.0, 0.001 * k, -0.098);
    s[k].odometer_mps = 0.5 * k;
  }
  return s;
}

// A source over a series that throws at record fail_at (when set), as a file with a bad line.
class Failing final : public ImuSource {
 public:
  Failing(const ImuSeries& s, size_t fail_at) : inner_(s), fail_at_(fail_at) {}
  void Rewind() override {
    inner_.Rewind();
    read_ = 0;
  }
  bool Next(ImuSample* x) override {
    if (read_ == fail_at_) throw std::runtime_error("bad record " + std::to_string(read_));
    ++read_;
    return inner_.Next(x);
  }
  ImuSpan Span() const override { return inner_.Span(); }

 private:
  ImuSeriesSource inner_;
  size_t fail_at_;
  size_t read_ = 0;
};

std::vector<ImuSample> ReadAll(ImuSource* s) {
  std::vector<ImuSample> out;
  ImuSample x;
  while (s->Next(&x)) out.push_back(x);
  return out;
}

void ExpectSame(const ImuSeries& a, const std::vector<ImuSample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].t_s, b[k].t_s) << k;
    ASSERT_EQ(a[k].dtheta_rad, b[k].dtheta_rad) << k;
    ASSERT_EQ(a[k].dv_mps, b[k].dv_mps) << k;
    ASSERT_EQ(a[k].odometer_mps, b[k].odometer_mps) << k;
  }
}

TEST(ImuSource, SeriesSourceReadsAndRewinds) {
  const ImuSeries s = MakeSeries(57);
  ImuSeriesSource src(s);
  EXPECT_EQ(src.Span().count, 57u);
  EXPECT_EQ(src.Span().first_t_s, s.front().t_s);
  EXPECT_EQ(src.Span().last_t_s, s.back().t_s);
  EXPECT_EQ(src.Series(), &s);
  ExpectSame(s, ReadAll(&src));
  src.Rewind();
  ExpectSame(s, ReadAll(&src));
}

// Every chunk size, including 1 and ones that divide the count or not: the same records in
// the same order, again after each Rewind, also after a Rewind in the middle of a pass.
TEST(ImuSource, PrefetchingGivesTheInnerRecordsForAnyChunkSize) {
  const ImuSeries s = MakeSeries(1000);
  for (size_t chunk : {1, 3, 10, 999, 1000, 1001, 4096}) {
    PrefetchingSource p(std::make_unique<ImuSeriesSource>(s), chunk);
    EXPECT_EQ(p.Span().count, 1000u);
    EXPECT_EQ(p.Series(), &s);
    ExpectSame(s, ReadAll(&p));  // first use without Rewind
    ImuSample x;
    EXPECT_FALSE(p.Next(&x));    // stays at the end
    for (int pass = 0; pass < 3; ++pass) {
      p.Rewind();
      for (int k = 0; k < 17; ++k) ASSERT_TRUE(p.Next(&x));
      p.Rewind();  // abandons the pass
      ExpectSame(s, ReadAll(&p));
    }
  }
  // An empty source.
  const ImuSeries empty;
  PrefetchingSource p(std::make_unique<ImuSeriesSource>(empty), 8);
  ImuSample x;
  EXPECT_FALSE(p.Next(&x));
}

// The inner source's error reaches the reader after the records before it, not earlier.
TEST(ImuSource, PrefetchingThrowsTheInnerErrorAtItsRecord) {
  const ImuSeries s = MakeSeries(300);
  for (size_t chunk : {1, 7, 64, 512}) {
    for (size_t fail_at : {0, 1, 63, 64, 200}) {
      PrefetchingSource p(std::make_unique<Failing>(s, fail_at), chunk);
      p.Rewind();
      ImuSample x;
      for (size_t k = 0; k < fail_at; ++k) ASSERT_TRUE(p.Next(&x)) << chunk << " " << k;
      EXPECT_THROW(p.Next(&x), std::runtime_error) << chunk << " " << fail_at;
      // A new pass starts over and fails at the same place.
      p.Rewind();
      size_t good = 0;
      try {
        while (p.Next(&x)) ++good;
        ADD_FAILURE() << "no error";
      } catch (const std::runtime_error&) {
        EXPECT_EQ(good, fail_at);
      }
    }
  }
  // Destroyed in the middle of a pass: the reading thread stops.
  {
    PrefetchingSource p(std::make_unique<ImuSeriesSource>(s), 2);
    ImuSample x;
    ASSERT_TRUE(p.Next(&x));
  }
}

}  // namespace
}  // namespace memsgins::imu
