#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "test_helpers.hpp"
#include "unik_search/core/experiment.hpp"

namespace unik {
namespace {

ExperimentSpec smallSpec() {
  ExperimentSpec spec;
  spec.trials = 6;
  spec.every = 5;
  spec.seed = 3;
  ExperimentSetting random;
  random.grid = {6, 6, 15.0};
  random.targets = 2;
  random.methods = {InferenceMethod::kUnik, InferenceMethod::kNats, InferenceMethod::kLu};
  random.team.max_measurements = 30;
  spec.settings.push_back(random);
  ExperimentSetting ts = random;
  ts.policy = Policy::kThompson;
  ts.methods = {InferenceMethod::kUnik, InferenceMethod::kNats};
  ts.team.agents = 2;
  ts.team.max_measurements = 20;
  spec.settings.push_back(ts);
  return spec;
}

std::string csvText(const std::vector<CsvRow>& rows) {
  std::ostringstream out;
  writeCsv(out, rows);
  return out.str();
}

TEST(Experiment, IdenticalOutputWhateverTheThreadCount) {
  ExperimentSpec one = smallSpec();
  one.threads = 1;
  ExperimentSpec two = smallSpec();
  two.threads = 2;
  ExperimentSpec three = smallSpec();
  three.threads = 3;
  const std::string reference = csvText(runExperiment(one));
  EXPECT_EQ(csvText(runExperiment(two)), reference);
  EXPECT_EQ(csvText(runExperiment(three)), reference);
  EXPECT_GT(reference.size(), 100u);
}

TEST(Experiment, MergedShardsEqualASingleRun) {
  const std::vector<CsvRow> whole = runExperiment(smallSpec());
  std::vector<std::vector<CsvRow>> shards;
  for (int i = 0; i < 3; ++i) {
    ExperimentSpec spec = smallSpec();
    spec.shard_index = i;
    spec.shard_count = 3;
    // Through the CSV text, as the merge tool sees it.
    std::istringstream in(csvText(runExperiment(spec)));
    std::vector<CsvRow> rows;
    std::string error;
    ASSERT_TRUE(readCsv(in, &rows, &error)) << error;
    shards.push_back(rows);
  }
  std::vector<CsvRow> merged;
  std::string error;
  ASSERT_TRUE(mergeRows(shards, &merged, &error)) << error;
  EXPECT_EQ(csvText(merged), csvText(whole));
  // The same shard twice is refused.
  shards.push_back(shards[0]);
  EXPECT_FALSE(mergeRows(shards, &merged, &error));
  EXPECT_NE(error.find("duplicate"), std::string::npos);
}

TEST(Experiment, RowsMarkFirstRecoveryAndLastMeasurement) {
  TrialTrace trace;
  trace.method = InferenceMethod::kUnik;
  trace.recovered = {0, 0, 0, 1, 1, 0, 1};
  const auto rows = traceRows(trace, 1, 5, 0, 5, -1.0);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].measurements, 4);
  EXPECT_EQ(rows[0].full_recovery, 1);
  EXPECT_EQ(rows[1].measurements, 5);
  EXPECT_EQ(rows[1].full_recovery, 1);
  EXPECT_EQ(rows[2].measurements, 7);
}

// A hand-made trace that recovers at 4, drops at 6, recovers again at 7 and
// holds to its budget T = 9: first recovery 4, held recovery 7, and a row at
// each (every 5: rows 4, 5, 7, 9). held_recovery is 0 before 7, 1 from it.
TEST(Experiment, HeldRecoveryIsTheMeasurementAfterWhichRecoveryNeverDrops) {
  TrialTrace trace;
  trace.method = InferenceMethod::kOccupancy;
  trace.budget = 9;
  trace.recovered = {0, 0, 0, 1, 1, 0, 1, 1, 1};
  ASSERT_TRUE(trace.heldRecoveryKnown());
  EXPECT_EQ(trace.firstRecovery(), 4);
  EXPECT_EQ(trace.heldRecovery(), 7);
  const auto rows = traceRows(trace, 1, 5, 0, 5, -1.0);
  ASSERT_EQ(rows.size(), 4u);
  const int measurements[] = {4, 5, 7, 9};
  const int full[] = {1, 1, 1, 1};
  const int held[] = {0, 0, 1, 1};
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].measurements, measurements[i]) << i;
    EXPECT_EQ(rows[i].full_recovery, full[i]) << i;
    EXPECT_EQ(rows[i].held_recovery, held[i]) << i;
  }
  // Recovered only at the very end: held from T. Not recovered at T: never held.
  trace.recovered = {1, 1, 0, 0, 0, 0, 0, 0, 1};
  EXPECT_EQ(trace.heldRecovery(), 9);
  trace.recovered = {1, 1, 1, 1, 1, 1, 1, 1, 0};
  EXPECT_EQ(trace.heldRecovery(), -1);
  for (const CsvRow& row : traceRows(trace, 1, 5, 0, 5, -1.0)) EXPECT_EQ(row.held_recovery, 0) << row.measurements;
  // Recovered throughout: held from the first measurement.
  trace.recovered.assign(9, 1);
  EXPECT_EQ(trace.heldRecovery(), 1);
  // Stopped at recovery before the budget: held recovery is unknown (-1 in every row).
  trace.recovered = {0, 0, 1};
  EXPECT_FALSE(trace.heldRecoveryKnown());
  EXPECT_THROW(trace.heldRecovery(), std::logic_error);
  for (const CsvRow& row : traceRows(trace, 1, 5, 0, 5, -1.0)) EXPECT_EQ(row.held_recovery, -1);
}

// The trials of runExperiment know their budget: a run to T reports held
// recovery in 0/1 rows consistent with full_recovery (1 from the held
// measurement on, every row after it recovered); a stop-at-recovery run that
// stopped early reports it unknown. Both survive the CSV round trip.
TEST(Experiment, TrialsRunToTheBudgetReportHeldRecoveryAndStoppedOnesDoNot) {
  for (bool stop : {false, true}) {
    ExperimentSpec spec = smallSpec();
    for (ExperimentSetting& s : spec.settings) s.team.stop_at_recovery = stop;
    std::istringstream in(csvText(runExperiment(spec)));
    std::vector<CsvRow> rows;
    std::string error;
    ASSERT_TRUE(readCsv(in, &rows, &error)) << error;
    std::map<std::tuple<std::string, std::string, int>, std::vector<CsvRow>> trials;
    for (const CsvRow& r : rows) trials[{r.inference, r.policy, r.trial}].push_back(r);
    int held_somewhere = 0;
    for (const auto& [key, trial] : trials) {
      const int budget = trial.front().policy == "random" ? 30 : 20;
      const bool ran_to_budget = trial.back().measurements == budget;
      int previous_held = 0;
      for (const CsvRow& r : trial) {
        if (!ran_to_budget) {
          EXPECT_EQ(r.held_recovery, -1);
          continue;
        }
        ASSERT_TRUE(r.held_recovery == 0 || r.held_recovery == 1);
        EXPECT_GE(r.held_recovery, previous_held) << "held is sticky";
        if (r.held_recovery == 1) {
          EXPECT_EQ(r.full_recovery, 1);
        }
        previous_held = r.held_recovery;
      }
      if (ran_to_budget) {
        EXPECT_EQ(trial.back().held_recovery, trial.back().full_recovery);
        held_somewhere += trial.back().held_recovery;
      }
    }
    if (!stop) {
      EXPECT_GT(held_somewhere, 0);
    }
  }
}

// A hand-made trace (T = 9) that recovers at 4, drops at 6 and holds from
// 7, and whose team declared at 6 (a wrong declaration: not recovered at 6).
// Rows every 5 plus 4 (first), 6 (declared), 7 (held), 9 (last); declared is
// sticky: 0 before 6, 1 from it.
TEST(Experiment, DeclaredColumnIsStickyFromTheDeclarationMeasurement) {
  TrialTrace trace;
  trace.method = InferenceMethod::kOccupancy;
  trace.budget = 9;
  trace.recovered = {0, 0, 0, 1, 1, 0, 1, 1, 1};
  trace.declared_at = 6;
  ASSERT_TRUE(trace.declarationKnown());
  const auto rows = traceRows(trace, 1, 5, 0, 5, -1.0);
  ASSERT_EQ(rows.size(), 5u);
  const int measurements[] = {4, 5, 6, 7, 9};
  const int full[] = {1, 1, 0, 1, 1};
  const int declared[] = {0, 0, 1, 1, 1};
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].measurements, measurements[i]) << i;
    EXPECT_EQ(rows[i].full_recovery, full[i]) << i;
    EXPECT_EQ(rows[i].declared, declared[i]) << i;
  }
  // Ran to T without declaring: 0 throughout.
  trace.declared_at = -1;
  for (const CsvRow& row : traceRows(trace, 1, 5, 0, 5, -1.0)) EXPECT_EQ(row.declared, 0) << row.measurements;
  // Stopped at recovery (3 of 9) without declaring: unknown; having declared at 2: known.
  trace.recovered = {0, 0, 1};
  EXPECT_FALSE(trace.declarationKnown());
  for (const CsvRow& row : traceRows(trace, 1, 5, 0, 5, -1.0)) EXPECT_EQ(row.declared, -1);
  trace.declared_at = 2;
  const auto stopped = traceRows(trace, 1, 5, 0, 5, -1.0);
  ASSERT_EQ(stopped.size(), 2u);  // the declaration (2) and the first recovery, also the last (3)
  EXPECT_EQ(stopped[0].measurements, 2);
  EXPECT_EQ(stopped[0].declared, 1);
  EXPECT_EQ(stopped[1].declared, 1);
  EXPECT_EQ(stopped[1].held_recovery, -1);
}

// runExperiment's trials declare by the rule: the declared column is sticky,
// it round-trips through the CSV, and a trial declares where its method's
// belief reached 1 - delta (here: occupancy on a 6x6 grid with 2 targets
// declares in some trials within 30 measurements, and UnIK's Gaussian rule too or not:
// only stickiness is asserted for it).
TEST(Experiment, DeclarationsRoundTripAndStaySticky) {
  ExperimentSpec spec = smallSpec();
  spec.settings[0].methods = {InferenceMethod::kUnik, InferenceMethod::kOccupancy};
  spec.settings[0].team.max_measurements = 60;
  std::istringstream in(csvText(runExperiment(spec)));
  std::vector<CsvRow> rows;
  std::string error;
  ASSERT_TRUE(readCsv(in, &rows, &error)) << error;
  std::map<std::tuple<std::string, std::string, int>, int> last_declared;
  int occupancy_declared = 0;
  for (const CsvRow& r : rows) {
    ASSERT_TRUE(r.declared == 0 || r.declared == 1) << "every trial ran to its budget";
    const auto key = std::make_tuple(r.inference, r.policy, r.trial);
    if (last_declared.count(key)) {
      EXPECT_GE(r.declared, last_declared[key]) << "declared is sticky";
    }
    last_declared[key] = r.declared;
  }
  for (const auto& [key, declared] : last_declared) {
    if (std::get<0>(key) == "occupancy") occupancy_declared += declared;
  }
  EXPECT_GT(occupancy_declared, 0);
}

TEST(Experiment, CsvReaderReadsFilesWrittenBeforeTheDeclaredColumn) {
  std::istringstream old(
      "inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery,sensor\n"
      "unik,ts,1,5,0,10,1,1,paper\n");
  std::vector<CsvRow> rows;
  std::string error;
  ASSERT_TRUE(readCsv(old, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].held_recovery, 1);
  EXPECT_EQ(rows[0].declared, -1);
  EXPECT_EQ(rows[0].sensor, "paper");
  std::istringstream bad("inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery,declared\n"
                         "unik,ts,1,5,0,10,1,1,2\n");
  EXPECT_FALSE(readCsv(bad, &rows, &error));
  EXPECT_NE(error.find("line 2"), std::string::npos);
}

TEST(Experiment, CsvReaderReadsFilesWrittenBeforeTheHeldColumn) {
  std::istringstream old(
      "inference,policy,agents,targets,trial,measurements,full_recovery,location_noise\nunik,ts,1,5,0,10,1,0.5\n");
  std::vector<CsvRow> rows;
  std::string error;
  ASSERT_TRUE(readCsv(old, &rows, &error)) << error;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].held_recovery, -1);
  EXPECT_EQ(rows[0].location_noise, 0.5);
  std::istringstream bad("inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery\n"
                         "unik,ts,1,5,0,10,1,2\n");
  EXPECT_FALSE(readCsv(bad, &rows, &error));
  EXPECT_NE(error.find("line 2"), std::string::npos);
}

TEST(Experiment, CsvReaderNamesTheBadLine) {
  std::vector<CsvRow> rows;
  std::string error;
  std::istringstream bad_header("a,b\n");
  EXPECT_FALSE(readCsv(bad_header, &rows, &error));
  EXPECT_NE(error.find("line 1"), std::string::npos);
  std::istringstream bad_row(
      "inference,policy,agents,targets,trial,measurements,full_recovery\nunik,ts,1,5,0,10,1\nunik,ts,1,x,0,10,1\n");
  EXPECT_FALSE(readCsv(bad_row, &rows, &error));
  EXPECT_NE(error.find("line 3"), std::string::npos);
  std::istringstream bad_method(
      "inference,policy,agents,targets,trial,measurements,full_recovery\nfoo,ts,1,5,0,10,1\n");
  EXPECT_FALSE(readCsv(bad_method, &rows, &error));
}

// unik_sim: a bad argument prints usage, exits 2 and writes nothing.
class UnikSimCli : public test::ToolTest {
 protected:
  UnikSimCli() : ToolTest("unik_sim_cli_test") {}
  int run(const std::string& args) { return runTool(UNIK_SIM_EXECUTABLE, args); }
};

TEST_F(UnikSimCli, RejectsBadArgumentsWithoutWritingAnything) {
  const std::string out = (dir_ / "out.csv").string();
  const std::vector<std::string> bad = {
      "--grid 16 --out " + out,          "--grid 0x4 --out " + out,
      "--targets -1 --out " + out,       "--targets 300 --grid 16x16 --out " + out,
      "--inference unik,foo --out " + out, "--policy greedy --out " + out,
      "--trials 0 --out " + out,         "--comm-loss 1.5 --out " + out,
      "--threads 0 --out " + out,        "--shard 3/3 --out " + out,
      "--shard x --out " + out,          "--bogus --out " + out,
      "--trials",                        "--figure fig9 --out " + dir_.string(),
      "--every 0 --out " + out,          "--seed -3 --out " + out,
      "--sweep-location-noise 0,-1 --out " + out, "--max-measurements 10abc --out " + out,
      "--declare-delta 0 --out " + out,  "--declare-delta 0.5 --out " + out,
      "--declare-delta -1 --out " + out, "--declare-delta nan --out " + out,
      "--declare-delta x --out " + out,  "--declare-delta --out " + out,
      "--declare-persist 0 --out " + out,
      ""};
  for (const std::string& args : bad) {
    EXPECT_EQ(run(args), 2) << args << "\n" << output_;
    EXPECT_NE(output_.find("usage"), std::string::npos) << args << "\n" << output_;
    EXPECT_TRUE(std::filesystem::is_empty(dir_)) << args;
    if (args.rfind("--declare-delta", 0) == 0) {
      EXPECT_NE(output_.find("--declare-delta"), std::string::npos) << args << "\n" << output_;
    }
  }
}

TEST_F(UnikSimCli, RunsASmallExperimentAndWritesTheCsv) {
  const std::string out = (dir_ / "out.csv").string();
  ASSERT_EQ(run("--grid 6x6 --targets 1 --trials 2 --max-measurements 20 --every 10 "
                "--inference unik,nats --seed 1 --out " + out),
            0)
      << output_;
  std::ifstream in(out);
  std::vector<CsvRow> rows;
  std::string error;
  ASSERT_TRUE(readCsv(in, &rows, &error)) << error;
  EXPECT_GE(rows.size(), 8u);
  // Every trial ran to its budget: held recovery known in every row, and at
  // the last measurement it equals full recovery (held iff recovered at T).
  for (const CsvRow& r : rows) {
    EXPECT_TRUE(r.held_recovery == 0 || r.held_recovery == 1) << r.measurements;
    if (r.measurements == 20) {
      EXPECT_EQ(r.held_recovery, r.full_recovery);
    }
  }
  EXPECT_EQ(run("--help"), 0);
  EXPECT_NE(output_.find("held_recovery"), std::string::npos);
  EXPECT_NE(output_.find("--inference"), std::string::npos);
}


// Figs. 2-4 carry the occupancy filter as an extra curve: random actions in
// Fig. 2 (on the same measurements as the paper's three), its own Thompson
// planner beside TS-UnIK and NATS-TS in Fig. 4a; and its rows are those of a
// plain occupancy run with the same seed (each Thompson method runs alone).
TEST_F(UnikSimCli, FiguresCarryOccupancyAsAnExtraCurve) {
  auto read = [&](const std::filesystem::path& path) {
    std::ifstream in(path);
    std::vector<CsvRow> rows;
    std::string error;
    EXPECT_TRUE(readCsv(in, &rows, &error)) << path << ": " << error;
    return rows;
  };
  auto series = [](const std::vector<CsvRow>& rows) {
    std::set<std::pair<std::string, std::string>> s;
    for (const CsvRow& r : rows) s.emplace(r.inference, r.policy);
    return s;
  };
  ASSERT_EQ(run("--figure fig4a --trials 2 --no-plot --out " + dir_.string()), 0) << output_;
  const std::vector<CsvRow> fig4a = read(dir_ / "fig4a.csv");
  EXPECT_EQ(series(fig4a), (std::set<std::pair<std::string, std::string>>{
                               {"unik", "ts"}, {"nats", "ts"}, {"occupancy", "ts"}}));
  const std::string alone = (dir_ / "occupancy_ts.csv").string();
  ASSERT_EQ(run("--inference occupancy --policy ts --targets 1 --max-measurements 150 --every 5 --trials 2 --out " +
                alone),
            0)
      << output_;
  std::vector<CsvRow> occupancy_rows;
  for (const CsvRow& r : fig4a) {
    if (r.inference == "occupancy") occupancy_rows.push_back(r);
  }
  const std::vector<CsvRow> plain = read(alone);
  ASSERT_EQ(occupancy_rows.size(), plain.size());
  for (size_t i = 0; i < plain.size(); ++i) {
    EXPECT_EQ(occupancy_rows[i].trial, plain[i].trial);
    EXPECT_EQ(occupancy_rows[i].measurements, plain[i].measurements);
    EXPECT_EQ(occupancy_rows[i].full_recovery, plain[i].full_recovery) << "row " << i;
  }
  ASSERT_EQ(run("--figure fig2a --trials 1 --no-plot --out " + dir_.string()), 0) << output_;
  EXPECT_EQ(series(read(dir_ / "fig2a.csv")),
            (std::set<std::pair<std::string, std::string>>{
                {"unik", "random"}, {"nats", "random"}, {"lu", "random"}, {"occupancy", "random"}}));
}

}  // namespace
}  // namespace unik
