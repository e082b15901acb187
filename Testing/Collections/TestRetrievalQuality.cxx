// The headline number of the Collections issue: leave-one-out retrieval on
// ../shared/data/bones with its class labels, through `shapesim index` and
// `shapesim matrix --index` at the default resolution.
//  - by class, reflections allowed: NN >= 0.97, mAP >= 0.93;
//  - by class and side, proper rotations only: NN >= 0.90, mAP >= 0.85;
// both also when a query sees only the bones of other subjects.
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
const fs::path Bones = fs::path(SHAPESIM_SHARED_DATA) / "bones";
const fs::path Out = fs::path(SHAPESIM_TEST_OUTPUT) / "retrieval";

std::string Capture(const std::string& command, int* code)
{
  FILE* pipe = popen(command.c_str(), "r");
  std::string text;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    text.append(buffer.data(), n);
  const int status = pclose(pipe);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return text;
}
}

TEST(RetrievalQuality, BonesLeaveOneOut)
{
  if (!fs::exists(Bones / "labels.csv"))
  {
    GTEST_SKIP() << "no " << Bones;
  }
  fs::create_directories(Out);
  const fs::path db = Out / "bones.db";
  fs::remove(db);
  int code = 0;
  Capture(
    std::string(SHAPESIM_EXECUTABLE) + " index " + Bones.string() + " -o " + db.string() + " -q",
    &code);
  ASSERT_EQ(code, 0);
  struct Case
  {
    const char* Options;
    double NN, MAP;
  };
  // The same targets when each query sees only other subjects' bones.
  for (const Case& c : { Case{ "--label-by class --allow-reflection", 0.97, 0.93 },
         Case{ "--label-by class,side", 0.90, 0.85 },
         Case{ "--label-by class --allow-reflection --unseen-by subject", 0.97, 0.93 },
         Case{ "--label-by class,side --unseen-by subject", 0.90, 0.85 } })
  {
    const std::string json =
      Capture(std::string(SHAPESIM_EXECUTABLE) + " matrix --index " + db.string() + " --labels " +
                (Bones / "labels.csv").string() + " " + c.Options + " --png none --json -q",
        &code);
    ASSERT_EQ(code, 0) << c.Options;
    const auto report = nlohmann::json::parse(json);
    const auto& r = report["retrieval"];
    std::ofstream(Out / (std::string("retrieval ") + c.Options + ".json")) << r.dump(2);
    EXPECT_GE(r["nearest_neighbour_accuracy"].get<double>(), c.NN) << c.Options << "\n"
                                                                   << r.dump(1);
    EXPECT_GE(r["mean_average_precision"].get<double>(), c.MAP) << c.Options;
    EXPECT_GE(r["queries"].get<int>(), 40) << c.Options;
  }
}
