// SPDX-License-Identifier: MIT
#include "pggpm/io/binary.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <string>

#include "pggpm/io/file.hpp"

namespace {

std::string sample_record() {
  pggpm::io::BinaryWriter w("TEST", 3);
  w.pod(std::int32_t{-7});
  w.pod(0.1);
  w.boolean(true);
  w.string("hello");
  Eigen::Matrix<float, 2, 3> m;
  m << 1, 2, 3, 4, 5, 6;
  w.matrix(m);
  return w.finish();
}

TEST(Binary, RoundTripsExactly) {
  const std::string rec = sample_record();
  pggpm::io::BinaryReader r(rec, "TEST", 3, "test record");
  EXPECT_EQ(r.pod<std::int32_t>(), -7);
  EXPECT_EQ(r.pod<double>(), 0.1);
  EXPECT_TRUE(r.boolean());
  EXPECT_EQ(r.string(), "hello");
  Eigen::MatrixXf m;
  r.matrix(m, 2, 3);
  EXPECT_EQ(m(1, 2), 6.0f);
  EXPECT_EQ(m(0, 1), 2.0f);
  r.expect_end();
}

void expect_refused(const std::string& rec, const char* tag, std::uint32_t version, const std::string& needle) {
  try {
    pggpm::io::BinaryReader r(rec, tag, version, "test record");
    Eigen::MatrixXd wrong;
    r.pod<std::int32_t>();
    r.pod<double>();
    r.boolean();
    r.string();
    r.matrix(wrong, 2, 3);
    FAIL() << "accepted; expected an error containing '" << needle << "'";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Binary, RefusesWrongMagicTagVersionSizeAndCorruption) {
  const std::string good = sample_record();
  std::string bad_magic = good;
  bad_magic[0] = 'X';
  expect_refused(bad_magic, "TEST", 3, "wrong magic");
  expect_refused(good, "GPMD", 3, "wrong record type");
  expect_refused(good, "TEST", 4, "unsupported version 3");
  expect_refused(good.substr(0, good.size() - 5), "TEST", 3, "size mismatch");
  expect_refused(good.substr(0, 10), "TEST", 3, "truncated");
  std::string flipped = good;
  flipped[30] ^= 0x10;
  expect_refused(flipped, "TEST", 3, "checksum");
  expect_refused(good, "TEST", 3, "scalar is 4 bytes wide");  // float stored, double asked
}

TEST(Binary, EmptyMatrixRoundTrips) {
  pggpm::io::BinaryWriter w("TEST", 1);
  w.matrix(Eigen::MatrixXd(3, 0));
  const std::string rec = w.finish();
  pggpm::io::BinaryReader r(rec, "TEST", 1, "test record");
  Eigen::MatrixXd m(2, 2);
  r.matrix(m, 3, 0);
  r.expect_end();
  EXPECT_EQ(m.rows(), 3);
  EXPECT_EQ(m.cols(), 0);
}

TEST(File, AtomicWriteReplacesAndLeavesNoTemporary) {
  const std::string path = ::testing::TempDir() + "pggpm_atomic_test.bin";
  pggpm::io::write_file_atomic(path, "first");
  pggpm::io::write_file_atomic(path, "second");
  EXPECT_EQ(pggpm::io::read_file(path), "second");
  EXPECT_EQ(std::fopen((path + ".tmp").c_str(), "rb"), nullptr);
  std::remove(path.c_str());
  EXPECT_THROW(pggpm::io::read_file(path), pggpm::Error);
}

TEST(File, UnwritableDirectoryIsAClearError) {
  try {
    pggpm::io::write_file_atomic("/nonexistent-dir/x.bin", "data");
    FAIL();
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.bin"), std::string::npos);
  }
}

}  // namespace
