// SPDX-License-Identifier: MIT
#include "pggpm/experiment/run_directory.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "pggpm/io/file.hpp"

namespace pggpm::experiment {
namespace {

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "pggpm_run_directory_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(d);  // does not follow symbolic links
  make_directories(d);
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(RunDirectory, ASecondOwnerIsRefusedUntilTheFirstIsGone) {
  const std::string d = fresh_dir("lock") + "/out";
  {
    const RunDirectory first(d);  // creates it
    EXPECT_TRUE(is_directory(d));
    // flock locks belong to the open file description: a second open in this process
    // conflicts exactly as another process would.
    const std::string m = error_of([&] { RunDirectory second(d); });
    EXPECT_NE(m.find("'" + d + "' is in use by another process"), std::string::npos) << m;
  }
  EXPECT_EQ(error_of([&] { RunDirectory again(d); }), "no error");
}

TEST(RunDirectory, AnEmptyPathIsRefused) {
  EXPECT_NE(error_of([] { RunDirectory d(""); }).find("the output directory is empty"), std::string::npos);
}

TEST(RunDirectory, OverwriteRemovesOutputsOnlyAndRefusesForeignFiles) {
  const std::string d = fresh_dir("overwrite");
  const OutputLayout layout{{"config.json", "episodes.csv"}, {{"policies", {".pggpm"}}}};
  const RunDirectory dir(d);
  io::write_file_atomic(d + "/config.json", "{}");
  io::write_file_atomic(d + "/config.json.tmp.123.0", "left by a killed writer");
  make_directories(d + "/policies");
  io::write_file_atomic(d + "/policies/a-seed0.pggpm", "p");
  EXPECT_TRUE(layout.foreign_entries(dir).empty());
  io::write_file_atomic(d + "/policies/notes.txt", "mine");
  EXPECT_EQ(layout.foreign_entries(dir), std::vector<std::string>({"policies/notes.txt"}));
  const std::string m = error_of([&] { layout.remove_outputs(dir); });
  EXPECT_NE(m.find("holds 'policies/notes.txt', which is not an output"), std::string::npos) << m;
  EXPECT_TRUE(path_exists(d + "/config.json"));  // nothing removed before the refusal
  ::unlink((d + "/policies/notes.txt").c_str());
  layout.remove_outputs(dir);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(RunDirectory, ASymlinkedOutputFolderIsForeign) {
  const std::string d = fresh_dir("symlink_folder");
  const std::string elsewhere = fresh_dir("symlink_folder_target");
  io::write_file_atomic(elsewhere + "/precious.pggpm", "keep");
  ASSERT_EQ(::symlink(elsewhere.c_str(), (d + "/policies").c_str()), 0);
  const OutputLayout layout{{"config.json"}, {{"policies", {".pggpm"}}}};
  const RunDirectory dir(d);
  EXPECT_EQ(layout.foreign_entries(dir), std::vector<std::string>({"policies"}));
  EXPECT_NE(error_of([&] { layout.remove_outputs(dir); }), "no error");
  EXPECT_EQ(io::read_file(elsewhere + "/precious.pggpm"), "keep");
}

TEST(LineAppender, AppendsWholeLinesAndRefusesALink) {
  const std::string d = fresh_dir("append");
  io::write_file_atomic(d + "/rows.csv", "header\n");
  {
    LineAppender a(d + "/rows.csv");
    a.append("1\n");
    a.append("2\n3\n");
    EXPECT_THROW(a.append("partial"), std::logic_error);
  }
  EXPECT_EQ(io::read_file(d + "/rows.csv"), "header\n1\n2\n3\n");
  ASSERT_EQ(::symlink((d + "/rows.csv").c_str(), (d + "/link.csv").c_str()), 0);
  EXPECT_NE(error_of([&] { LineAppender b(d + "/link.csv"); }).find("cannot open"), std::string::npos);
}

TEST(WriteFileAtomic, ReplacesAPlantedLinkWithoutWritingThroughIt) {
  const std::string d = fresh_dir("atomic_link");
  io::write_file_atomic(d + "/victim", "precious");
  ASSERT_EQ(::symlink((d + "/victim").c_str(), (d + "/out.json").c_str()), 0);
  io::write_file_atomic(d + "/out.json", "new");
  EXPECT_EQ(io::read_file(d + "/victim"), "precious");
  EXPECT_EQ(io::read_file(d + "/out.json"), "new");
  struct stat st {};
  ASSERT_EQ(::lstat((d + "/out.json").c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  // No temporary is left beside the target.
  EXPECT_EQ(directory_entries(d), std::vector<std::string>({"out.json", "victim"}));
}

TEST(WriteFileAtomic, ConcurrentWritersNeverShareATemporaryFile) {
  // Two writers of one target used to share "<file>.tmp" (and could interleave into it).
  // Each write now has its own temporary: the result is one writer's bytes, whole.
  const std::string d = fresh_dir("atomic_race");
  const std::string a(1 << 16, 'a'), b(1 << 16, 'b');
  std::thread t1([&] {
    for (int i = 0; i < 20; ++i) io::write_file_atomic(d + "/f", a);
  });
  std::thread t2([&] {
    for (int i = 0; i < 20; ++i) io::write_file_atomic(d + "/f", b);
  });
  t1.join();
  t2.join();
  const std::string got = io::read_file(d + "/f");
  EXPECT_TRUE(got == a || got == b);
  EXPECT_EQ(directory_entries(d), std::vector<std::string>({"f"}));
}

TEST(ReadFile, RefusesMoreThanItsLimitWithoutReadingEverything) {
  const std::string m = error_of([] { io::read_file("/dev/zero", 1000); });
  EXPECT_NE(m.find("'/dev/zero' is larger than 1000 bytes"), std::string::npos) << m;
  const std::string d = fresh_dir("read_limit");
  io::write_file_atomic(d + "/f", std::string(1000, 'x'));
  EXPECT_EQ(io::read_file(d + "/f", 1000).size(), 1000u);
  EXPECT_NE(error_of([&] { io::read_file(d + "/f", 999); }), "no error");
}

}  // namespace
}  // namespace pggpm::experiment
