// shapesim's outputs under hostile conditions: a full disk at any byte of any
// output file, a read-only target, a run killed while writing, and a file
// name that is not UTF-8. Every failure exits 1 with one stderr line naming
// the path, and leaves neither a partial output nor a temporary behind.
// The file-system tests mount small tmpfs instances (root in CI) and skip
// themselves where mounting is not permitted.
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace
{
const std::string Exe = SHAPESIM_EXECUTABLE;
// One folder per test process: ctest runs the tests in parallel.
const fs::path Work = fs::path(SHAPESIM_TEST_OUTPUT) / ("faults-" + std::to_string(getpid()));

struct Result
{
  int Code = -1;
  std::string Out, Err;
};

std::string Quote(const std::string& text)
{
  std::string quoted = "'";
  for (char c : text)
  {
    quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return quoted + "'";
}

Result Shapesim(const std::vector<std::string>& arguments)
{
  std::string command = "env -u DISPLAY " + Quote(Exe);
  for (const std::string& argument : arguments)
  {
    command += " " + Quote(argument);
  }
  const fs::path err = Work / "stderr.txt";
  command += " 2>" + Quote(err.string());
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe)
  {
    return result;
  }
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
  {
    result.Out.append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  result.Code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  result.Err = text.str();
  return result;
}

std::vector<std::string> Lines(const std::string& text)
{
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    lines.push_back(line);
  }
  return lines;
}

std::set<std::string> Entries(const fs::path& directory)
{
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory))
  {
    names.insert(entry.path().filename().string());
  }
  return names;
}

// The failure contract: exit 1, exactly one stderr line, naming `path`
// (and, if given, the system's reason).
void ExpectOneLineFailure(const Result& r, const std::string& path, const std::string& reason)
{
  EXPECT_EQ(r.Code, 1) << r.Err;
  const std::vector<std::string> lines = Lines(r.Err);
  ASSERT_EQ(lines.size(), 1u) << r.Err;
  EXPECT_NE(lines[0].find(path), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find(reason), std::string::npos) << lines[0];
  EXPECT_EQ(lines[0].rfind("shapesim: error: cannot write ", 0), 0u) << lines[0];
  EXPECT_EQ(r.Out, "");
}

// A tmpfs of `size` bytes mounted for the lifetime of the object.
class Tmpfs
{
public:
  Tmpfs(const fs::path& directory, size_t size)
    : Directory(directory)
  {
    fs::create_directories(directory);
    const std::string options = "size=" + std::to_string(size);
    if (mount("tmpfs", directory.c_str(), "tmpfs", 0, options.c_str()) == 0)
    {
      this->Mounted = true;
    }
    else
    {
      this->Error = std::strerror(errno);
    }
  }
  ~Tmpfs()
  {
    if (this->Mounted)
    {
      umount2(this->Directory.c_str(), MNT_DETACH);
    }
    std::error_code ignored;
    fs::remove(this->Directory, ignored);
  }
  bool ReadOnly()
  {
    return mount("tmpfs", this->Directory.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
  // Fills the file system until `leave` bytes are free.
  void Fill(size_t leave)
  {
    const fs::path filler = this->Directory / "filler";
    fs::remove(filler);
    struct statvfs info;
    statvfs(this->Directory.c_str(), &info);
    const size_t free = static_cast<size_t>(info.f_bavail) * info.f_frsize;
    ASSERT_GT(free, leave);
    std::ofstream out(filler, std::ios::binary);
    const std::string zeros(free - leave, '\0');
    out.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
    out.close();
    statvfs(this->Directory.c_str(), &info);
    ASSERT_LE(static_cast<size_t>(info.f_bavail) * info.f_frsize, leave + 4096);
  }
  fs::path Directory;
  bool Mounted = false;
  std::string Error;
};

#define SKIP_UNLESS_MOUNTED(tmpfs)                                                                 \
  if (!(tmpfs).Mounted)                                                                            \
  {                                                                                                \
    GTEST_SKIP() << "cannot mount a tmpfs here (" << (tmpfs).Error << "); needs root";             \
  }

class OutputFaults : public ::testing::Test
{
protected:
  void SetUp() override
  {
    fs::create_directories(Work);
    Banana = (Work / "banana.ply").string();
    Apple = (Work / "apple.ply").string();
    ASSERT_EQ(Shapesim({ "generate", "banana", "--random-pose", "3", "-o", Banana, "-q" }).Code, 0);
    ASSERT_EQ(Shapesim({ "generate", "apple", "--random-pose", "4", "-o", Apple, "-q" }).Code, 0);
  }
  std::string Banana, Apple;
};

// The size of each file a successful run writes into `directory`.
std::map<std::string, size_t> Sizes(const fs::path& directory)
{
  std::map<std::string, size_t> sizes;
  for (const auto& entry : fs::directory_iterator(directory))
  {
    sizes[entry.path().filename().string()] = static_cast<size_t>(entry.file_size());
  }
  return sizes;
}

std::vector<std::string> CompareArguments(const std::string& a,
  const std::string& b,
  const fs::path& out)
{
  return { "compare", a, b, "--out", out.string(), "--resolution", "24", "-q" };
}
}

TEST_F(OutputFaults, SdfOntoAFullDiskFailsAtAnyByteAndLeavesNothing)
{
  // The whole field's size, from a run with room.
  const fs::path whole = Work / "whole.vti";
  ASSERT_EQ(Shapesim({ "sdf", Banana, "-o", whole.string(), "--resolution", "40", "-q" }).Code, 0);
  const size_t size = fs::file_size(whole);
  ASSERT_GT(size, 16384u);

  Tmpfs disk(Work / "full", 1 << 20);
  SKIP_UNLESS_MOUNTED(disk);
  const std::string target = (disk.Directory / "f.vti").string();
  for (size_t leave : { size_t(0), size / 2, size - 4096 })
  {
    SCOPED_TRACE("free bytes: " + std::to_string(leave));
    disk.Fill(leave);
    const Result r = Shapesim({ "sdf", Banana, "-o", target, "--resolution", "40", "-q" });
    ExpectOneLineFailure(r, target, "No space left on device");
    EXPECT_EQ(Entries(disk.Directory), std::set<std::string>{ "filler" });
  }
  // With room it succeeds, and nothing but the field is left.
  disk.Fill(size + 65536);
  const Result ok = Shapesim({ "sdf", Banana, "-o", target, "--resolution", "40", "-q" });
  EXPECT_EQ(ok.Code, 0) << ok.Err;
  EXPECT_EQ(Entries(disk.Directory), (std::set<std::string>{ "f.vti", "filler" }));
  EXPECT_EQ(fs::file_size(target), size);
}

TEST_F(OutputFaults, CompareOutOntoAFullDiskFailsInsideEveryFileAndLeavesNothing)
{
  const fs::path whole = Work / "whole";
  const Result first = Shapesim(CompareArguments(Apple, Banana, whole));
  ASSERT_EQ(first.Code, 0) << first.Err;
  const std::map<std::string, size_t> sizes = Sizes(whole);
  ASSERT_EQ(sizes.size(), 7u);
  size_t total = 0;
  for (const auto& [name, size] : sizes)
  {
    total += size;
  }

  Tmpfs disk(Work / "full", total + (1 << 20));
  SKIP_UNLESS_MOUNTED(disk);
  const fs::path out = disk.Directory / "c";
  // In the order compare writes them: the disk fills half way into each.
  size_t before = 0;
  for (const char* name : { "A_aligned.vtp",
         "B.vtp",
         "fields.vti",
         "histograms.csv",
         "histograms.png",
         "compare.png",
         "report.json" })
  {
    SCOPED_TRACE(name);
    // tmpfs allocates whole pages: round each file up.
    const size_t leave = before + sizes.at(name) / 2 / 4096 * 4096;
    disk.Fill(leave);
    const Result r = Shapesim(CompareArguments(Apple, Banana, out));
    ExpectOneLineFailure(r, (out / name).string(), "No space left on device");
    EXPECT_EQ(Entries(disk.Directory), std::set<std::string>{ "filler" });
    before += (sizes.at(name) + 4095) / 4096 * 4096;
  }
  // With room: the whole folder, and an earlier one is replaced whole.
  disk.Fill(total + 65536 * 4);
  Result r = Shapesim(CompareArguments(Apple, Banana, out));
  ASSERT_EQ(r.Code, 0) << r.Err;
  EXPECT_EQ(Entries(disk.Directory), (std::set<std::string>{ "c", "filler" }));
  EXPECT_EQ(Sizes(out).size(), 7u);
  // Replacing it needs room for a second copy: with too little, the first
  // stays as it was.
  disk.Fill(total / 2);
  r = Shapesim(CompareArguments(Apple, Banana, out));
  ExpectOneLineFailure(r, out.string(), "No space left on device");
  EXPECT_EQ(Entries(disk.Directory), (std::set<std::string>{ "c", "filler" }));
  EXPECT_EQ(Sizes(out), Sizes(whole));
}

TEST_F(OutputFaults, MatrixWritesCsvAndPictureTogetherOrNeither)
{
  const fs::path whole = Work / "whole.csv";
  const std::vector<std::string> inputs = { Banana, Apple, "--resolution", "8", "-q" };
  auto matrix = [&](const fs::path& csv)
  {
    std::vector<std::string> arguments = { "matrix" };
    arguments.insert(arguments.end(), inputs.begin(), inputs.end());
    arguments.push_back("-o");
    arguments.push_back(csv.string());
    return Shapesim(arguments);
  };
  ASSERT_EQ(matrix(whole).Code, 0);
  const size_t png = fs::file_size(Work / "whole.png");
  ASSERT_GT(png, 8192u);

  Tmpfs disk(Work / "full", 1 << 20);
  SKIP_UNLESS_MOUNTED(disk);
  const fs::path csv = disk.Directory / "m.csv";
  // Room for the CSV, not for the picture; then no room at all.
  for (size_t leave : { png / 2 / 4096 * 4096, size_t(0) })
  {
    SCOPED_TRACE("free bytes: " + std::to_string(leave));
    disk.Fill(leave);
    const Result r = matrix(csv);
    ExpectOneLineFailure(r, disk.Directory.string(), "No space left on device");
    EXPECT_EQ(Entries(disk.Directory), std::set<std::string>{ "filler" });
  }
  disk.Fill(png + 65536);
  const Result ok = matrix(csv);
  EXPECT_EQ(ok.Code, 0) << ok.Err;
  EXPECT_EQ(Entries(disk.Directory), (std::set<std::string>{ "filler", "m.csv", "m.png" }));
}

TEST_F(OutputFaults, ReadOnlyTargetsFailWithOneLineNamingThePath)
{
  Tmpfs disk(Work / "readonly", 1 << 20);
  SKIP_UNLESS_MOUNTED(disk);
  ASSERT_TRUE(disk.ReadOnly()) << std::strerror(errno);
  const std::string reason = "Read-only file system";
  const std::string vti = (disk.Directory / "f.vti").string();
  ExpectOneLineFailure(
    Shapesim({ "sdf", Banana, "-o", vti, "--resolution", "16", "-q" }), vti, reason);
  const std::string out = (disk.Directory / "c").string();
  ExpectOneLineFailure(Shapesim(CompareArguments(Apple, Banana, out)), out, reason);
  const std::string csv = (disk.Directory / "m.csv").string();
  ExpectOneLineFailure(
    Shapesim({ "matrix", Banana, Apple, "--resolution", "8", "-o", csv, "-q" }), csv, reason);
  // align's writer failure printed a vtkInformation dump before.
  for (const char* name : { "a.vtp", "a.stl", "a.obj" })
  {
    const std::string surface = (disk.Directory / name).string();
    ExpectOneLineFailure(
      Shapesim({ "align", Banana, Apple, "-o", surface, "-q" }), surface, reason);
  }
  const std::string generated = (disk.Directory / "g.ply").string();
  ExpectOneLineFailure(Shapesim({ "generate", "box", "-o", generated, "-q" }), generated, reason);
  EXPECT_TRUE(Entries(disk.Directory).empty());
}

TEST_F(OutputFaults, AKilledCompareLeavesTemporariesTheNextRunRemoves)
{
  const fs::path directory = Work / "killed";
  fs::create_directories(directory);
  // A temporary of a live process (this one) must survive the clean-up.
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  std::string tag = host[0] ? host : "host";
  std::replace(tag.begin(), tag.end(), '-', '_');
  const std::string live = ".shapesim-tmp-" + tag + "-" + std::to_string(getpid()) + "-0-c";
  std::ofstream(directory / live) << "in use";

  const fs::path out = directory / "c";
  std::vector<std::string> arguments = CompareArguments(Apple, Banana, out);
  arguments.insert(arguments.begin(), Exe);
  std::vector<char*> argv;
  for (std::string& argument : arguments)
  {
    argv.push_back(&argument[0]);
  }
  argv.push_back(nullptr);
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, Exe.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  // Kill it as soon as its temporary folder has a file in it.
  const std::string prefix = ".shapesim-tmp-" + tag + "-" + std::to_string(child) + "-";
  fs::path killedTemporary;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (killedTemporary.empty() && std::chrono::steady_clock::now() < deadline)
  {
    for (const auto& entry : fs::directory_iterator(directory))
    {
      const std::string name = entry.path().filename().string();
      std::error_code error;
      if (name.rfind(prefix, 0) == 0 && !fs::is_empty(entry.path(), error) && !error)
      {
        killedTemporary = entry.path();
      }
    }
    if (killedTemporary.empty())
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_FALSE(killedTemporary.empty()) << "compare never started writing";
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(fs::exists(killedTemporary));
  EXPECT_FALSE(fs::exists(out));

  // The next run writing into that folder removes the dead run's temporary.
  const Result r = Shapesim({ "sdf", Banana, "-o", (directory / "f.vti").string(), "-q" });
  ASSERT_EQ(r.Code, 0) << r.Err;
  EXPECT_FALSE(fs::exists(killedTemporary));
  EXPECT_EQ(Entries(directory), (std::set<std::string>{ "f.vti", live }));
  // And compare runs whole into the same place, removing what a killed run
  // of an earlier version left for it (no pid in its name).
  fs::create_directories(directory / ".c.tmp-3141592653");
  std::ofstream(directory / ".c.tmp-3141592653" / "A_aligned.vtp") << "<VTKFile";
  const Result again = Shapesim(CompareArguments(Apple, Banana, out));
  ASSERT_EQ(again.Code, 0) << again.Err;
  EXPECT_EQ(Entries(directory), (std::set<std::string>{ "c", "f.vti", live }));
}

TEST_F(OutputFaults, JsonWorksForFileNamesThatAreNotUtf8)
{
  const std::string name = (Work / "bad\xff\xfe name.ply").string();
  fs::copy_file(Banana, name, fs::copy_options::overwrite_existing);
  const std::string replaced = "bad\xef\xbf\xbd\xef\xbf\xbd name.ply"; // two U+FFFD

  Result r = Shapesim({ "props", name, "--json" });
  ASSERT_EQ(r.Code, 0) << r.Err;
  nlohmann::json json = nlohmann::json::parse(r.Out);
  EXPECT_NE(json.dump().find(replaced), std::string::npos) << r.Out;

  const std::string vti = (Work / "utf8.vti").string();
  fs::remove(vti);
  r = Shapesim({ "sdf", name, "-o", vti, "--resolution", "16", "--json", "-q" });
  ASSERT_EQ(r.Code, 0) << r.Err;
  json = nlohmann::json::parse(r.Out);
  EXPECT_NE(json["file"].get<std::string>().find(replaced), std::string::npos);
  EXPECT_TRUE(fs::exists(vti));

  const fs::path out = Work / "utf8-compare";
  fs::remove_all(out);
  r = Shapesim(
    { "compare", name, Apple, "--out", out.string(), "--resolution", "16", "--json", "-q" });
  ASSERT_EQ(r.Code, 0) << r.Err;
  json = nlohmann::json::parse(r.Out);
  EXPECT_NE(json["a"].get<std::string>().find(replaced), std::string::npos);
  std::ifstream report(out / "report.json");
  EXPECT_NO_THROW(nlohmann::json::parse(report));
}

TEST_F(OutputFaults, AReportLostOnAFullStandardOutputIsAFailure)
{
  if (!fs::exists("/dev/full"))
  {
    GTEST_SKIP() << "no /dev/full here";
  }
  const fs::path err = Work / "stderr.txt";
  for (const char* json : { "--json", "" })
  {
    SCOPED_TRACE(json);
    const std::string command = "env -u DISPLAY " + Quote(Exe) + " props " + Quote(Banana) + " " +
                                json + " >/dev/full 2>" + Quote(err.string());
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1);
    std::ifstream in(err);
    std::stringstream text;
    text << in.rdbuf();
    const std::vector<std::string> lines = Lines(text.str());
    ASSERT_EQ(lines.size(), 1u) << text.str();
    EXPECT_EQ(lines[0].rfind("shapesim: error: cannot write standard output", 0), 0u) << lines[0];
  }
}
