#include "pgm/output_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pgm_output_file_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  fs::path dir_;
};

TEST_F(OutputFileTest, WritesARegularFileThroughATemporaryThatIsGoneAfterCommit) {
  const fs::path p = dir_ / "out.txt";
  pgm::write_output_file(p, [](std::ostream& o) { o << "hello\n"; });
  EXPECT_EQ(read(p), "hello\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(OutputFileTest, LeavesThePreviousFileWhenTheBodyThrows) {
  const fs::path p = dir_ / "out.txt";
  write(p, "old");
  EXPECT_THROW(pgm::write_output_file(p,
                                      [](std::ostream& o) {
                                        o << "new";
                                        throw std::runtime_error("stop");
                                      }),
               std::runtime_error);
  EXPECT_EQ(read(p), "old");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(OutputFileTest, WritesTheTargetOfASymbolicLinkAndKeepsTheLink) {
  const fs::path target = dir_ / "target.txt";
  const fs::path link = dir_ / "link.txt";
  write(target, "old");
  fs::create_symlink("target.txt", link);
  pgm::write_output_file(link, [](std::ostream& o) { o << "new"; });
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(read(target), "new");
}

TEST_F(OutputFileTest, CreatesTheTargetOfADanglingLinkThroughAChainOfLinks) {
  fs::create_symlink("b", dir_ / "a");
  fs::create_symlink(dir_ / "c", dir_ / "b");
  pgm::write_output_file(dir_ / "a", [](std::ostream& o) { o << "x"; });
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "a")));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "b")));
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir_ / "c")));
  EXPECT_EQ(read(dir_ / "c"), "x");
}

TEST_F(OutputFileTest, RefusesALoopOfLinks) {
  fs::create_symlink("b", dir_ / "a");
  fs::create_symlink("a", dir_ / "b");
  EXPECT_THROW(pgm::OutputFile(dir_ / "a"), pgm::OutputError);
}

TEST_F(OutputFileTest, RefusesADirectory) {
  try {
    pgm::OutputFile out(dir_);
    FAIL() << "a directory was accepted";
  } catch (const pgm::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos);
    EXPECT_EQ(e.file(), dir_.string());
  }
}

TEST_F(OutputFileTest, WritesAFifoInPlace) {
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = read(fifo); });
  {
    pgm::OutputFile out(fifo);
    EXPECT_TRUE(out.in_place());
    out.stream() << "through the pipe";
    out.commit();
  }
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(entries(), 1u);
}

TEST_F(OutputFileTest, ADeviceIsWrittenInPlaceAndAFullOneIsAnError) {
  if (!fs::is_character_file("/dev/full")) GTEST_SKIP() << "no /dev/full";
  pgm::OutputFile out("/dev/full");
  // Checked before anything is written: the device must never be replaced.
  ASSERT_TRUE(out.in_place());
  out.stream() << std::string(1 << 16, 'x');
  EXPECT_THROW(out.commit(), pgm::OutputError);
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

TEST_F(OutputFileTest, DevNullIsWrittenInPlace) {
  ASSERT_TRUE(fs::is_character_file("/dev/null"));
  pgm::OutputFile out("/dev/null");
  ASSERT_TRUE(out.in_place());
  out.stream() << "discarded";
  out.commit();
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST_F(OutputFileTest, WritersThatTakeANameWriteTheTemporary) {
  const fs::path p = dir_ / "named.bin";
  write(p, "old");
  pgm::OutputFile out(p);
  const fs::path w = out.path_for_writing();
  EXPECT_NE(w, p);
  write(w, "new");
  EXPECT_EQ(read(p), "old");
  out.commit();
  EXPECT_EQ(read(p), "new");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(OutputFileTest, AnUncommittedFileLeavesNothingBehind) {
  {
    pgm::OutputFile out(dir_ / "never.txt");
    out.stream() << "abandoned";
  }
  EXPECT_EQ(entries(), 0u);
}

TEST(EnsureNotAnInput, RefusesTheSameFileByAnySpelling) {
  const fs::path dir = fs::temp_directory_path() / ("pgm_not_an_input_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  const fs::path in = dir / "model.uai";
  std::ofstream(in) << "MARKOV\n";
  fs::create_symlink(in, dir / "link.uai");
  fs::create_hard_link(in, dir / "hard.uai");
  EXPECT_THROW(pgm::ensure_not_an_input(in, {in}), pgm::OutputError);
  EXPECT_THROW(pgm::ensure_not_an_input(dir / "sub" / ".." / "model.uai", {in}), pgm::OutputError);
  EXPECT_THROW(pgm::ensure_not_an_input(dir / "link.uai", {in}), pgm::OutputError);
  EXPECT_THROW(pgm::ensure_not_an_input(dir / "hard.uai", {in}), pgm::OutputError);
  EXPECT_NO_THROW(pgm::ensure_not_an_input(dir / "other.uai", {in}));
  EXPECT_NO_THROW(pgm::ensure_not_an_input("-", {in}));
  EXPECT_NO_THROW(pgm::ensure_not_an_input("/dev/null", {in, "/dev/null"}));
  // Neither exists yet: compared by path.
  EXPECT_THROW(pgm::ensure_not_an_input(dir / "new.txt", {dir / "sub" / ".." / "new.txt"}), pgm::OutputError);
  try {
    pgm::ensure_not_an_input(in, {dir / "x", in});
  } catch (const pgm::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("is also an input"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(StaleTemporaries, AreRecognisedByNameAndRemovedOnlyWhenTheirWriterIsGone) {
  EXPECT_TRUE(pgm::is_temporary_name(".events.jsonl.partial-1234"));
  EXPECT_FALSE(pgm::is_temporary_name("events.jsonl.partial-1234"));
  EXPECT_FALSE(pgm::is_temporary_name(".events.jsonl.partial-"));
  EXPECT_FALSE(pgm::is_temporary_name(".events.jsonl.partial-12a"));
  EXPECT_FALSE(pgm::is_temporary_name("events.jsonl"));
  EXPECT_EQ(pgm::temporary_path_for("/a/b/out.txt").parent_path(), fs::path("/a/b"));
  EXPECT_TRUE(pgm::is_temporary_name(pgm::temporary_path_for("/a/b/out.txt").filename().string()));

  const fs::path dir = fs::temp_directory_path() / ("pgm_stale_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A process that has ended: its pid is free once it has been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  const fs::path stale = dir / (".events.jsonl.partial-" + std::to_string(child));
  const fs::path live = pgm::temporary_path_for(dir / "world.json");
  const fs::path other = dir / "events.jsonl";
  for (const auto& p : {stale, live, other}) std::ofstream(p) << "x";
  EXPECT_EQ(pgm::remove_stale_temporaries(dir), 1u);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  fs::remove_all(dir);
}

}  // namespace
