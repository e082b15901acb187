// `shapesim glinfo`: creates a window with no X display and reports what it
// runs on, as JSON with --json; clear exit codes for bad --gl values and for
// machines where no context can be made.
#include "ShapeSimTestGLBackends.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace
{
struct CommandRun
{
  int ExitCode = -1;
  std::string Out;
};

// Runs shapesim with `arguments` (stderr to a file) under `environment`.
// ctest runs these tests in parallel processes: one stderr file each.
std::string StderrPath()
{
  return std::string(SHAPESIM_TEST_OUTPUT) + "/glinfo-stderr-" + std::to_string(getpid()) + ".txt";
}

CommandRun Shapesim(const std::string& arguments, const std::string& environment = "")
{
  const std::string command = "env -u DISPLAY " + environment + " '" SHAPESIM_EXECUTABLE "' " +
                              arguments + " 2>'" + StderrPath() + "'";
  CommandRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe)
  {
    return run;
  }
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
  {
    run.Out.append(buffer, n);
  }
  const int status = pclose(pipe);
  run.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string Stderr()
{
  std::string text;
  if (FILE* file = std::fopen(StderrPath().c_str(), "r"))
  {
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0)
    {
      text.append(buffer, n);
    }
    std::fclose(file);
  }
  return text;
}
}

TEST(RenderingGlInfo, JsonForEachBackend)
{
  for (const std::string& backend : shapesim_testing::BuiltGLBackends())
  {
    const CommandRun run = Shapesim("glinfo --gl " + backend + " --json");
    ASSERT_EQ(run.ExitCode, 0) << backend << ": " << Stderr();
    const auto json = nlohmann::json::parse(run.Out, nullptr, false);
    ASSERT_FALSE(json.is_discarded()) << "not JSON: " << run.Out;
    EXPECT_EQ(json.at("backend"), backend);
    EXPECT_FALSE(json.at("vendor").get<std::string>().empty());
    EXPECT_FALSE(json.at("renderer").get<std::string>().empty());
    int major = 0, minor = 0;
    const auto version = json.at("version").get<std::string>();
    ASSERT_EQ(std::sscanf(version.c_str(), "%d.%d", &major, &minor), 2) << version;
    EXPECT_GE(major * 10 + minor, 32) << version;
    // A full build lists nothing as not built (and prints what it always did).
    EXPECT_EQ(json.contains("not_built"), !shapesim_testing::OSMesaBuilt()) << run.Out;
  }
}

TEST(RenderingGlInfo, EnvironmentSelectsBackendAndAutoPrefersEgl)
{
  if (!shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa not built (SHAPESIM_ENABLE_OSMESA=OFF)";
  }
  const CommandRun fromEnvironment = Shapesim("glinfo --json", "SHAPESIM_GL=osmesa");
  ASSERT_EQ(fromEnvironment.ExitCode, 0) << Stderr();
  EXPECT_EQ(nlohmann::json::parse(fromEnvironment.Out).at("backend"), "osmesa");
  const CommandRun automatic = Shapesim("glinfo --gl auto --json");
  ASSERT_EQ(automatic.ExitCode, 0) << Stderr();
  EXPECT_EQ(nlohmann::json::parse(automatic.Out).at("backend"), "egl");
  // Plain text names the backend too.
  const CommandRun text = Shapesim("glinfo --gl osmesa");
  ASSERT_EQ(text.ExitCode, 0) << Stderr();
  EXPECT_NE(text.Out.find("osmesa"), std::string::npos) << text.Out;
}

TEST(RenderingGlInfo, UnknownBackendIsAUsageError)
{
  const CommandRun run = Shapesim("glinfo --gl vulkan --json");
  EXPECT_EQ(run.ExitCode, 2);
  EXPECT_TRUE(run.Out.empty()) << run.Out;
  const std::string error = Stderr();
  EXPECT_NE(error.find("vulkan"), std::string::npos) << error;
  EXPECT_NE(error.find("osmesa"), std::string::npos) << error;
}

TEST(RenderingGlInfo, NoContextIsAnEnvironmentFailure)
{
  // Mesa told to offer at most OpenGL 3.1: neither backend can make the 3.2
  // core context VTK needs. That is the machine's fault: exit 1, a message
  // naming what failed for each backend, nothing on stdout.
  const CommandRun run = Shapesim("glinfo --json", "MESA_GL_VERSION_OVERRIDE=3.1");
  EXPECT_EQ(run.ExitCode, 1);
  EXPECT_TRUE(run.Out.empty()) << run.Out;
  const std::string error = Stderr();
  EXPECT_NE(error.find("EGL: "), std::string::npos) << error;
  EXPECT_NE(error.find("eglCreateContext"), std::string::npos) << error;
  EXPECT_NE(error.find("OSMesa: "), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), error.size() - 1) << "one line expected: " << error;
}

TEST(RenderingGlInfo, OSMesaNotBuiltIsSaid)
{
  if (shapesim_testing::OSMesaBuilt())
  {
    GTEST_SKIP() << "OSMesa is built";
  }
  // Asked for: exit 1 (the build's limit, not the input's) with the reason.
  const CommandRun run = Shapesim("glinfo --gl osmesa --json");
  EXPECT_EQ(run.ExitCode, 1);
  EXPECT_TRUE(run.Out.empty()) << run.Out;
  const std::string error = Stderr();
  EXPECT_NE(error.find("OSMesa: not built"), std::string::npos) << error;
  // Listed by a working context, in JSON and text.
  const CommandRun json = Shapesim("glinfo --json");
  ASSERT_EQ(json.ExitCode, 0) << Stderr();
  EXPECT_EQ(nlohmann::json::parse(json.Out).at("not_built"), nlohmann::json::array({ "osmesa" }));
  const CommandRun text = Shapesim("glinfo");
  ASSERT_EQ(text.ExitCode, 0) << Stderr();
  EXPECT_NE(text.Out.find("not built: osmesa"), std::string::npos) << text.Out;
}
