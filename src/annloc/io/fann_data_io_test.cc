#include "annloc/io/fann_data_io.h"

#include <unistd.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "gtest/gtest.h"

#if __has_include(<floatfann.h>)
#include <floatfann.h>
#define ANNLOC_IO_HAVE_FANN 1
#endif

namespace annloc::io {
namespace {

namespace fs = std::filesystem;

class FannDataIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("annloc_fann_data_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(FannDataIoTest, ParsesFannsXorExample) {
  const std::string xor_data = "4 2 1\n-1 -1 \n-1 \n-1 1 \n1 \n1 -1 \n1 \n1 1 \n-1 \n";
  const nn::TrainData d = ParseFannData(xor_data, "xor.data");
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d.num_inputs, 2);
  EXPECT_EQ(d.input(1)[1], 1.0f);
  EXPECT_EQ(d.output(3)[0], -1.0f);
  EXPECT_EQ(FormatFannData(d), xor_data);  // FANN's own layout
  // CRLF and arbitrary line breaks are fine.
  std::string crlf;
  for (char c : xor_data) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  EXPECT_EQ(FormatFannData(ParseFannData(crlf, "crlf.data")), xor_data);
  EXPECT_EQ(ParseFannData("1 2 1 0.5\n\n 0.25 1", "x").inputs[1], 0.25f);
}

// Every value is the correctly rounded one, as from_chars (and libfann's
// fscanf) give it, in both precisions: short decimals (the fast path),
// long ones, exponents and signs, drawn from a fixed seed.
TEST_F(FannDataIoTest, ValuesAreCorrectlyRoundedInBothPrecisions) {
  std::mt19937_64 gen(7);
  std::vector<std::string> toks;
  for (int i = 0; i < 200000; ++i) {
    std::string t = gen() % 3 == 0 ? "-" : "";
    const int int_digits = static_cast<int>(gen() % 6), frac_digits = static_cast<int>(gen() % 12);
    for (int k = 0; k < int_digits; ++k) t += static_cast<char>('0' + gen() % 10);
    if (int_digits == 0 || frac_digits > 0) t += int_digits == 0 ? "0." : ".";
    for (int k = 0; k < frac_digits; ++k) t += static_cast<char>('0' + gen() % 10);
    if (gen() % 50 == 0) t += "e-" + std::to_string(gen() % 20);
    if (t.back() == '.') t += '5';
    toks.push_back(t);
  }
  toks.insert(toks.end(), {"16777216", "16777217", "0.16777217", "9007199254740993", "0.0000000001",
                           "1e22", "+0.5", "-0", "0.1", "0.7", "2.5e-5"});
  std::string text = std::to_string(toks.size()) + " 1 1\n";
  for (const std::string& t : toks) text += t + "\n0\n";
  const nn::TrainData f = ParseFannData<float>(text, "f.data");
  const nn::TrainDataD d = ParseFannData<double>(text, "d.data");
  for (size_t i = 0; i < toks.size(); ++i) {
    const std::string_view t = toks[i][0] == '+' ? std::string_view(toks[i]).substr(1) : toks[i];
    float ef = 0;
    double ed = 0;
    std::from_chars(t.data(), t.data() + t.size(), ef);
    std::from_chars(t.data(), t.data() + t.size(), ed);
    ASSERT_EQ(std::bit_cast<uint32_t>(f.inputs[i]), std::bit_cast<uint32_t>(ef)) << toks[i];
    ASSERT_EQ(std::bit_cast<uint64_t>(d.inputs[i]), std::bit_cast<uint64_t>(ed)) << toks[i];
  }
}

TEST_F(FannDataIoTest, RejectsMalformedFilesWithLine) {
  const struct {
    const char* text;
    const char* where;
  } bad[] = {
      {"", "x.data:1:"},
      {"2 2", "x.data:1:"},
      {"2 2 1\n1 2\n3\n4 5\n", "x.data:4:"},  // truncated
      {"1 2 1\n1 abc\n3\n", "x.data:2:"},
      {"1 2 1\n1 nan\n3\n", "x.data:2:"},
      {"1 2 1\n1 2\ninf\n", "x.data:3:"},
      {"1 2 1\n1 2\n3\n4\n", "x.data:4:"},  // extra values
      {"-1 2 1\n", "x.data:1:"},
      {"1 0 1\n3\n", "x.data:1:"},
      {"1 2 1\n1,5 2\n3\n", "x.data:2:"},  // decimal comma
  };
  for (const auto& b : bad) {
    try {
      ParseFannData(b.text, "x.data");
      ADD_FAILURE() << "accepted: " << b.text;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(b.where, 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(ReadFannData(dir_ / "missing.data"), InputError);
}

TEST_F(FannDataIoTest, WritesRoundedIntegersAndSixDecimals) {
  nn::TrainData d;
  d.Add(std::vector<float>{0.9999999f, -0.9999999f, 0.5f, 1e-7f, 123.25f},
        std::vector<float>{-3.0f});
  EXPECT_EQ(FormatFannData(d), "1 5 1\n1 -1 0.500000 0 123.250000 \n-3 \n");
  WriteFannData(dir_ / "d.data", d);
  EXPECT_EQ(ReadFile(dir_ / "d.data"), FormatFannData(d));
}

#ifdef ANNLOC_IO_HAVE_FANN
TEST_F(FannDataIoTest, LibfannFilesRoundTripByteIdentical) {
  struct fann_train_data* f = fann_create_train(50, 7, 3);
  srand(3);
  for (unsigned i = 0; i < 50; ++i) {
    for (unsigned j = 0; j < 7; ++j) {
      f->input[i][j] =
          (j % 3 == 0) ? static_cast<float>(rand() % 5 - 2) : 20.0f * rand() / RAND_MAX - 10.0f;
    }
    for (unsigned j = 0; j < 3; ++j) f->output[i][j] = 2.0f * rand() / RAND_MAX - 1.0f;
  }
  const fs::path p = dir_ / "fann.data";
  ASSERT_EQ(fann_save_train(f, p.c_str()), 0);
  const nn::TrainData d = ReadFannData(p);
  EXPECT_EQ(FormatFannData(d), ReadFile(p));
  // annloc-written data loads in libfann with the same values (to %f).
  const fs::path q = dir_ / "ours.data";
  WriteFannData(q, d);
  struct fann_train_data* g = fann_read_train_from_file(q.c_str());
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(fann_length_train_data(g), 50u);
  for (unsigned i = 0; i < 50; ++i) {
    for (unsigned j = 0; j < 7; ++j) EXPECT_NEAR(g->input[i][j], f->input[i][j], 5e-7 * 10);
  }
  fann_destroy_train(g);
  fann_destroy_train(f);
}
#endif

}  // namespace
}  // namespace annloc::io
