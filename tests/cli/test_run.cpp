// wsmoe run and predict: output files, thread-count determinism, error paths.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "cli/cli_harness.hpp"

using wsmoe_test::lines;
using wsmoe_test::run_wsmoe;
using wsmoe_test::slurp;
using wsmoe_test::split;
using wsmoe_test::TempDir;
using wsmoe_test::without_column;

TEST_CASE("wsmoe run writes every output file with the contract's columns") {
  TempDir dir("run-files");
  const auto result = run_wsmoe("run --set trials=2 --set days=2 --snapshots --out " + dir / "out");
  REQUIRE_MESSAGE(result.status == 0, result.err);
  CHECK(result.out.find("RMSE") != std::string::npos);
  for (const char* name : {"config.json", "summary.csv", "trials.csv", "curves.csv", "retention.csv",
                           "predictions.csv", "model.json", "output_errors.csv"})
    CHECK_MESSAGE(std::filesystem::exists(dir.path() / "out" / name), name);
  CHECK(lines(slurp(dir.path() / "out/summary.csv")).at(0) ==
        "dataset,method,days,bounds,splitting_threshold,trials,model_size_avg,ll_best,ll_avg,ll_std,rmse_best,"
        "rmse_avg,rmse_std,mse_best,mse_avg,mse_std,seconds,bwt_avg,bwt_rel_avg,learning_avg,nmse_avg,nmse_max_avg,"
        "test_set");
  CHECK(lines(slurp(dir.path() / "out/trials.csv")).at(0) ==
        "trial,seed,model_size,ll,rmse,mse,seconds,bwt,bwt_rel,learning,nmse,nmse_max,gate_variance,expert_variance,"
        "p_init,window");
  const auto errors = lines(slurp(dir.path() / "out/output_errors.csv"));
  CHECK(errors.at(0) == "trial,output,rmse,nmse");
  CHECK(errors.size() == 3);  // 2 trials, 1 output
  CHECK(errors.at(1).starts_with("0,y,"));
  CHECK(lines(slurp(dir.path() / "out/trials.csv")).size() == 3);
  const auto curves = lines(slurp(dir.path() / "out/curves.csv"));
  CHECK(curves.at(0) ==
        "trial,step,day,phase,iteration,model_size,ll,rmse,accepted,val_points,val_mean_ll_before,val_mean_ll_after,"
        "val_rmse_before,val_rmse_after,reason");
  CHECK(curves.at(1).rfind("0,0,1,wake,1,", 0) == 0);
  CHECK(lines(slurp(dir.path() / "out/retention.csv")).at(0) == "trial,after_day,region_day,rmse");
  CHECK(lines(slurp(dir.path() / "out/predictions.csv")).at(0) == "x,y,pred_y");
  CHECK(lines(slurp(dir.path() / "out/predictions.csv")).size() == 201);
  const auto config = nlohmann::json::parse(slurp(dir.path() / "out/config.json"));
  CHECK(config.at("config").at("days") == 2);
  CHECK(config.contains("version"));
  CHECK(config.contains("commit"));
  CHECK(std::filesystem::exists(dir.path() / "out/snapshots/trial-0-day-1-cycle-1-before.json"));
  const auto after = nlohmann::json::parse(slurp(dir.path() / "out/snapshots/trial-0-day-1-cycle-1-after.json"));
  CHECK(after.at("experts").at(0).contains("epsilon"));
  CHECK(after.contains("accepted"));
}

TEST_CASE("results are identical for 1 and 2 threads apart from seconds and the resolved threads") {
  TempDir dir("threads");
  const std::string common = "run --set trials=4 --set days=4 --set method=wake_sleep ";
  REQUIRE(run_wsmoe(common + "--set threads=1 --out " + dir / "one").status == 0);
  REQUIRE(run_wsmoe(common + "--set threads=2 --out " + dir / "two").status == 0);
  for (const char* name : {"curves.csv", "retention.csv", "predictions.csv", "model.json"})
    CHECK_MESSAGE(slurp(dir.path() / "one" / name) == slurp(dir.path() / "two" / name), name);
  for (const char* name : {"summary.csv", "trials.csv"})
    CHECK_MESSAGE(without_column(slurp(dir.path() / "one" / name), "seconds") ==
                      without_column(slurp(dir.path() / "two" / name), "seconds"),
                  name);
  auto one = nlohmann::json::parse(slurp(dir.path() / "one/config.json"));
  auto two = nlohmann::json::parse(slurp(dir.path() / "two/config.json"));
  CHECK(one["config"]["threads"] == 1);
  CHECK(two["config"]["threads"] == 2);
  one["config"].erase("threads");
  two["config"].erase("threads");
  CHECK(one == two);
}

TEST_CASE("wsmoe predict reproduces the best trial's predictions from model.json") {
  TempDir dir("predict");
  REQUIRE(run_wsmoe("run --set trials=3 --set days=2 --out " + dir / "out").status == 0);
  // predictions.csv has x,y,pred_y; predict reads the first D = 1 columns.
  const auto predicted = run_wsmoe("predict --model " + dir / "out/model.json" + " --input " +
                                   dir / "out/predictions.csv" + " --out " + dir / "again.csv");
  REQUIRE_MESSAGE(predicted.status == 0, predicted.err);
  const auto original = lines(slurp(dir.path() / "out/predictions.csv"));
  const auto again = lines(slurp(dir.path() / "again.csv"));
  REQUIRE(original.size() == again.size());
  CHECK(again.at(0) == "x,pred_0");
  for (std::size_t i = 1; i < original.size(); ++i) {
    const auto a = split(original[i]);
    const auto b = split(again[i]);
    CHECK(a.at(0) == b.at(0));
    CHECK(a.at(2) == b.at(1));  // the same double, printed the same way
  }
}

TEST_CASE("a run started from a model carries its days on") {
  TempDir dir("init-model");
  REQUIRE(run_wsmoe("run --set trials=1 --set days=2 --out " + dir / "first").status == 0);
  const auto second = run_wsmoe("run --set trials=1 --set days=3 --init-model " + dir / "first/model.json" +
                                " --out " + dir / "second");
  REQUIRE_MESSAGE(second.status == 0, second.err);
  const auto first_model = nlohmann::json::parse(slurp(dir.path() / "first/model.json"));
  const auto second_model = nlohmann::json::parse(slurp(dir.path() / "second/model.json"));
  CHECK(first_model.at("day") == 2);
  CHECK(second_model.at("day") == 5);
  const auto curves = lines(slurp(dir.path() / "second/curves.csv"));
  CHECK(curves.at(1).rfind("0,0,3,wake,", 0) == 0);  // the first day of the second run is day 3
}

