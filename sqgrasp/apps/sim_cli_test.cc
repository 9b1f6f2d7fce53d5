// sqgrasp-sim as a user runs it: the CI smoke run (2 rounds of primitives),
// the RESULTS.json contract, an external planner through --planner-cmd, and
// bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sqgrasp/testing/read_file.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using sqgrasp::test::ReadFile;
using ::testing::HasSubstr;

struct SimRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class SimCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("sqgrasp_sim_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  SimRun Run(const std::string& args) const {
    const std::string command = "cd '" + dir_.string() + "' && '" + SQGRASP_SIM_CLI + "' " + args +
                                " >stdout.txt 2>stderr.txt </dev/null";
    const int status = std::system(command.c_str());
    SimRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = ReadFile(dir_ / "stdout.txt");
    run.err = ReadFile(dir_ / "stderr.txt");
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return run;
  }

  fs::path dir_;
};

void CheckResults(const Json& doc, int rounds) {
  EXPECT_EQ(doc.at("schema"), "sqgrasp-sim/1");
  EXPECT_EQ(doc.at("rounds_run"), rounds);
  for (const char* key : {"gsr", "dr"}) {
    ASSERT_TRUE(doc.at(key).is_number()) << key;
    EXPECT_GE(doc[key].get<double>(), 0.0);
    EXPECT_LE(doc[key].get<double>(), 1.0);
  }
  for (const char* key : {"gsr_ci95", "dr_ci95"}) {
    ASSERT_EQ(doc.at(key).size(), 2u) << key;
    EXPECT_LE(doc[key][0].get<double>(), doc[key][1].get<double>());
  }
  const Json& totals = doc.at("totals");
  const int attempts = totals.at("attempts"), successes = totals.at("successes");
  const int placed = totals.at("objects_placed"), removed = totals.at("objects_removed");
  EXPECT_EQ(successes, removed);
  if (attempts > 0) {
    EXPECT_DOUBLE_EQ(doc["gsr"].get<double>(), double(successes) / attempts);
  }
  if (placed > 0) {
    EXPECT_DOUBLE_EQ(doc["dr"].get<double>(), double(removed) / placed);
  }
  ASSERT_EQ(doc.at("rounds").size(), static_cast<std::size_t>(rounds));
  int listed = 0;
  // GIGA's scales: packed 0.7–0.9, pile 0.8–1.0; one per object placed.
  const bool packed = doc.at("scenario") == "packed";
  for (const Json& round : doc["rounds"]) {
    listed += round.at("attempts").size();
    ASSERT_EQ(round.at("scales").size(), round.at("objects").size());
    for (const Json& scale : round["scales"]) {
      EXPECT_GE(scale.get<double>(), packed ? 0.7 : 0.8);
      EXPECT_LE(scale.get<double>(), packed ? 0.9 : 1.0);
    }
    // Only the top level carries gsr and dr.
    EXPECT_FALSE(round.contains("gsr"));
    EXPECT_FALSE(round.contains("dr"));
  }
  EXPECT_EQ(listed, attempts);
}

TEST_F(SimCliTest, SmokeRunWithPrimitivesWritesTheResults) {
  const SimRun run = Run(
      "--scenario packed --rounds 2 --objects primitives --seed 5 -o results.json --views-dir . "
      "--plot success.png");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_THAT(run.err, HasSubstr("GSR"));
  const Json doc = Json::parse(ReadFile(dir_ / "results.json"));
  CheckResults(doc, 2);
  EXPECT_EQ(doc.at("planner"), "sqgrasp");
  // Every view was kept as an organised PCD with its camera pose and its
  // exact instance labels.
  int views = 0, labels = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".pcd") continue;
    if (name.size() > 11 && name.substr(name.size() - 11) == "_labels.pcd") {
      ++labels;
      EXPECT_TRUE(fs::exists(dir_ / (name.substr(0, name.size() - 11) + ".pcd"))) << name;
    } else {
      ++views;
    }
  }
  EXPECT_GE(views, 1);
  EXPECT_EQ(labels, views);
  // sqgrasp-bench-segment scores the labelled views with the mOSD matcher.
  // The PCL supervoxel + LCCP peer row runs on the same views.
  const std::string bench = "cd '" + dir_.string() + "' && '" + SQGRASP_BENCH_SEGMENT +
                            "' --views . --mode euclidean --mode lccp --lccp-min-segment 3 "
                            "--repeats 1 -o seg.json 2>/dev/null";
  ASSERT_EQ(std::system(bench.c_str()), 0);
  const Json seg = Json::parse(ReadFile(dir_ / "seg.json"));
  EXPECT_EQ(seg.at("views"), labels);
  for (const char* mode : {"euclidean", "lccp"}) {
    const Json& scores = seg.at("modes").at(mode);
    // Primitives stand apart in packed scenes: most are found.
    EXPECT_GT(scores.at("true_positives").get<int>(), 0) << mode;
    EXPECT_EQ(scores.at("views").size(), static_cast<std::size_t>(labels)) << mode;
  }
  // lccp scores labels only: with --model-based it is refused.
  const std::string refused = "cd '" + dir_.string() + "' && '" + SQGRASP_BENCH_SEGMENT +
                              "' --views . --mode lccp --model-based -o no.json 2>/dev/null";
  EXPECT_NE(std::system(refused.c_str()), 0);
  EXPECT_FALSE(fs::exists(dir_ / "no.json"));
  EXPECT_TRUE(fs::exists(dir_ / "success.png"));
  // The same seed gives the same rounds.
  ASSERT_EQ(
      Run("--scenario packed --rounds 2 --objects primitives --seed 5 -o again.json").exit_code, 0);
  Json again = Json::parse(ReadFile(dir_ / "again.json"));
  Json rounds = doc["rounds"];
  // Planning times differ from run to run; nothing else may.
  for (Json* list : {&rounds, &again["rounds"]}) {
    for (Json& round : *list) {
      for (Json& attempt : round["attempts"]) attempt.erase("planning_ms");
    }
  }
  EXPECT_EQ(again["rounds"], rounds);
}

TEST_F(SimCliTest, PileAndBaselineAndAnExternalPlanner) {
  const SimRun pile =
      Run("--scenario pile --rounds 1 --objects primitives --planner baseline -o pile.json");
  ASSERT_EQ(pile.exit_code, 0) << pile.err;
  CheckResults(Json::parse(ReadFile(dir_ / "pile.json")), 1);
  // An external "planner" that proposes nothing: every round ends at once.
  std::ofstream(dir_ / "planner.sh") << "#!/bin/sh\n"
                                        "echo '{\"schema\": \"sqgrasp/1\", \"frame\": \"camera\", "
                                        "\"grasps\": []}' > \"$3\"\n"
                                        "test -s \"$1\"\n";
  fs::permissions(dir_ / "planner.sh", fs::perms::owner_all);
  const SimRun external =
      Run("--rounds 2 --objects primitives --planner-cmd './planner.sh {pcd} \"{camera_pose}\" "
          "{out_json}' -o ext.json");
  ASSERT_EQ(external.exit_code, 0) << external.err;
  const Json doc = Json::parse(ReadFile(dir_ / "ext.json"));
  CheckResults(doc, 2);
  EXPECT_EQ(doc.at("planner"), "external");
  EXPECT_EQ(doc.at("totals").at("attempts"), 0);
  for (const Json& round : doc["rounds"]) EXPECT_EQ(round.at("end"), "no_grasp");
}

TEST_F(SimCliTest, MaxObjectWidthLeavesOutObjectsWiderThanTheHand) {
  // Packed scales go up to 0.9: at 5 cm the 6 cm cylinder (5.4 cm) and the
  // 7 cm sphere (6.3 cm) no longer fit; the 5 cm box (4.5 cm) does.
  const SimRun run = Run("--rounds 2 --objects primitives --max-object-width 0.05 -o fit.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("2 object types wider than 0.05 m"));
  const Json doc = Json::parse(ReadFile(dir_ / "fit.json"));
  CheckResults(doc, 2);
  const Json& set = doc.at("object_set");
  EXPECT_EQ(set.at("max_object_width_m"), 0.05);
  ASSERT_EQ(set.at("excluded").size(), 2u);
  EXPECT_EQ(set.at("types").size(), 3u);
  for (const Json& name : set.at("excluded")) {
    EXPECT_THAT(name.get<std::string>(),
                testing::AnyOf(HasSubstr("sphere"), HasSubstr("cylinder")));
  }
  for (const Json& round : doc.at("rounds")) {
    for (const Json& object : round.at("objects")) {
      EXPECT_NE(std::find(set.at("types").begin(), set.at("types").end(), object),
                set.at("types").end())
          << object;
    }
  }
}

TEST_F(SimCliTest, BadInputIsAUsageError) {
  for (const auto& [args, problem] : std::vector<std::pair<std::string, std::string>>{
           {"--scenario heap --objects primitives", "--scenario 'heap'"},
           {"--rounds 0 --objects primitives", "rounds is 0"},
           {"--planner magic --objects primitives", "--planner 'magic'"},
           {"--objects no/such/dir", "no/such/dir"},
           {"--rounds 1 --objects primitives --planner-cmd false", "--planner-cmd 'false' failed"},
           {"--rounds 1 --objects primitives --max-object-width -1", "--max-object-width"},
           {"--rounds 1 --objects primitives --max-object-width 0.001", "leaves no object"},
           {"--rounds 1 --objects primitives --robot-base 0 0 0 1 0 0 0", "need --robot"},
           {"--rounds 1 --objects primitives --no-robot-filter", "need --robot"},
           {"--rounds 1 --objects primitives --robot kuka", "--robot kuka"},
           {"--rounds 1 --objects primitives --robot ur5 --robot-base -0.5 0 -0.3 1 0 0 0",
            "below the table"},
           {"--rounds 1 --objects primitives --robot ur5 --reach no/such.map", "--reach"},
           {"--rounds 1 --objects primitives --robot ur5 --planner baseline --no-robot-filter",
            "variants of the sqgrasp planner"}}) {
    const SimRun run = Run(args + " -o r.json");
    EXPECT_EQ(run.exit_code, 2) << args << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr(problem)) << args;
    EXPECT_FALSE(fs::exists(dir_ / "r.json")) << args;
  }
}

// With an arm: the planner variant, the arm and its outcomes in the results,
// and the summary line; and the robot-agnostic variant.
TEST_F(SimCliTest, AnArmCarriesTheHand) {
  const SimRun run = Run("--rounds 1 --objects primitives --robot ur5 -o arm.json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("sqgrasp+ik-filter planner"));
  EXPECT_THAT(run.err, HasSubstr("unreachable"));
  const Json doc = Json::parse(ReadFile(dir_ / "arm.json"));
  EXPECT_EQ(doc["planner"], "sqgrasp+ik-filter");
  EXPECT_EQ(doc["physics"]["arm"]["robot"], "ur5");
  EXPECT_TRUE(doc["outcomes"].contains("unreachable"));
  EXPECT_TRUE(doc["outcomes"].contains("arm_collision"));
  EXPECT_TRUE(doc.contains("arm_motion"));
  ASSERT_FALSE(doc["rounds"][0]["attempts"].empty());
  EXPECT_TRUE(doc["rounds"][0]["attempts"][0].contains("unreachable_reason"));

  const SimRun agnostic =
      Run("--rounds 1 --objects primitives --robot panda --robot-base -0.5 0 0 1 0 0 0 "
          "--no-robot-filter -o agnostic.json");
  ASSERT_EQ(agnostic.exit_code, 0) << agnostic.err;
  const Json other = Json::parse(ReadFile(dir_ / "agnostic.json"));
  EXPECT_EQ(other["planner"], "sqgrasp");
  EXPECT_EQ(other["physics"]["arm"]["robot"], "panda");
}

// `doc` without what is measured, not simulated: planning and wall times.
Json WithoutTimes(Json doc) {
  doc.erase("wall_time_s");
  doc.erase("planning_ms");
  for (Json& round : doc.at("rounds")) {
    round.erase("planning_ms_no_grasp");
    for (Json& attempt : round.at("attempts")) attempt.erase("planning_ms");
  }
  return doc;
}

TEST_F(SimCliTest, ShardsMergeIntoTheWholeRun) {
  const std::string run =
      "--rounds 3 --objects primitives --planner baseline --objects-per-round 3 "
      "--seed 4";
  ASSERT_EQ(Run(run + " -o whole.json").exit_code, 0);
  for (const char* shard : {"0/2", "1/2"}) {
    const SimRun part =
        Run(run + " --shard " + shard + " -o shard_" + std::string(1, shard[0]) + ".json");
    ASSERT_EQ(part.exit_code, 0) << part.err;
    EXPECT_THAT(part.err, HasSubstr(std::string("rounds (shard ") + shard + ")"));
  }
  const Json shard0 = Json::parse(ReadFile(dir_ / "shard_0.json"));
  EXPECT_EQ(shard0.at("shard").at("index"), 0);
  EXPECT_EQ(shard0.at("shard").at("count"), 2);
  ASSERT_EQ(shard0.at("rounds").size(), 2u);  // rounds 0 and 2
  EXPECT_EQ(shard0["rounds"][1].at("round"), 2);
  const Json whole = Json::parse(ReadFile(dir_ / "whole.json"));
  EXPECT_FALSE(whole.contains("shard"));

  const SimRun merge = Run("merge -o merged.json --plot merged.png shard_1.json shard_0.json");
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_EQ(merge.out, "");
  EXPECT_THAT(merge.err, HasSubstr("3 rounds (merged from 2 shards): GSR"));
  const Json merged = Json::parse(ReadFile(dir_ / "merged.json"));
  CheckResults(merged, 3);
  EXPECT_EQ(WithoutTimes(merged), WithoutTimes(whole));
  EXPECT_DOUBLE_EQ(
      merged.at("wall_time_s").get<double>(),
      shard0.at("wall_time_s").get<double>() +
          Json::parse(ReadFile(dir_ / "shard_1.json")).at("wall_time_s").get<double>());
  EXPECT_TRUE(fs::exists(dir_ / "merged.png"));
  // Without -o the document goes to stdout.
  const SimRun to_stdout = Run("merge shard_0.json shard_1.json");
  ASSERT_EQ(to_stdout.exit_code, 0) << to_stdout.err;
  EXPECT_EQ(Json::parse(to_stdout.out), merged);

  // Shards that are not all of one run.
  Json other = Json::parse(ReadFile(dir_ / "shard_1.json"));
  other["seed"] = 5;
  std::ofstream(dir_ / "other.json") << other.dump(2);
  for (const auto& [args, problem] : std::vector<std::pair<std::string, std::string>>{
           {"shard_0.json", "shard 1/2 is missing; pass the results of all 2 shards"},
           {"shard_0.json shard_1.json shard_0.json", "are both shard 0/2"},
           {"shard_0.json other.json", "are of different runs: their seed is 5 and 4"},
           {"whole.json", "the results of a whole run, not of a shard"},
           {"shard_0.json missing.json", "'missing.json' cannot be opened"},
           {"", "SHARD_RESULTS is required"}}) {
    const SimRun bad = Run("merge -o r.json " + args);
    EXPECT_EQ(bad.exit_code, 2) << args << ": " << bad.err;
    EXPECT_THAT(bad.err, HasSubstr(problem)) << args;
    EXPECT_FALSE(fs::exists(dir_ / "r.json")) << args;
  }
}

TEST_F(SimCliTest, BadShardsAreAUsageError) {
  for (const std::string shard : {"0/0", "3/2", "-1/2", "a/b", "1", "1/2/3", "2/2", " 1/2"}) {
    const SimRun run = Run("--rounds 2 --objects primitives --shard='" + shard + "' -o r.json");
    EXPECT_EQ(run.exit_code, 2) << shard << ": " << run.err;
    EXPECT_THAT(run.err, HasSubstr("--shard '" + shard + "' is not a shard I/N with 0 <= I < N"))
        << shard;
    EXPECT_FALSE(fs::exists(dir_ / "r.json")) << shard;
  }
  const SimRun empty = Run("--rounds 3 --objects primitives --shard 3/4 -o r.json");
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_THAT(empty.err, HasSubstr("shard 3/4: 4 shards for 3 rounds leave some without a round"));
  EXPECT_FALSE(fs::exists(dir_ / "r.json"));
  // Both help texts tell of sweeps.
  EXPECT_THAT(Run("--help").out, HasSubstr("--shard I/N"));
  EXPECT_THAT(Run("merge --help").out, HasSubstr("byte for byte"));
}

}  // namespace
