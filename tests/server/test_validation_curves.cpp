// What a validate row's rule compared, through the server: the store keeps it (schema version 4) and a
// version-3 store is migrated with empty figures on its old rows; GET /api/runs/{id}/curves and the SSE
// `curve` events carry the fields of curves.csv (experiment/curve_fields.hpp).
#include <cmath>
#include <limits>

#include "experiment/curve_fields.hpp"
#include "server/sqlite.hpp"
#include "server/store.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;
using wsmoe::Phase;
using wsmoe::ValidationCheck;
using wsmoe::ValidationReason;
using wsmoe::server::CurveRecord;
using wsmoe::server::Store;

namespace {

CurveRecord point(std::int64_t seq, Phase phase, std::optional<ValidationCheck> check = std::nullopt) {
  CurveRecord record;
  record.seq = seq;
  record.row.step = static_cast<int>(seq);
  record.row.point.phase = phase;
  record.row.point.ll = -1.0;
  record.row.point.rmse = 0.5;
  if (check) record.row.point.accepted = check->reason == ValidationReason::accepted ? 1 : 0;
  record.row.point.validation = check;
  return record;
}

void check_same(const ValidationCheck& a, const ValidationCheck& b) {
  CHECK(a.points == b.points);
  CHECK(a.ll_before == b.ll_before);
  CHECK(a.ll_after == b.ll_after);
  CHECK(a.rmse_before == b.rmse_before);
  CHECK(a.rmse_after == b.rmse_after);
  CHECK(a.reason == b.reason);
}

/// A small wake-sleep run validated by per_point_rmse on a holdout: validate rows with figures.
json holdout_run() {
  return {{"dataset", "sine"}, {"trials", 1}, {"days", 2},
          {"optimization", {{"iterations", 3}}},
          {"validation", {{"rule", "per_point_rmse"}, {"data", "holdout"}, {"holdout_fraction", 0.2}}}};
}

}  // namespace

TEST_CASE("the store keeps a validate row's figures and reason exactly; other rows have none") {
  TempDir dir;
  Store store(dir.str());
  const auto id = store.create_run(json::object(), std::nullopt);
  const ValidationCheck rejected{28, -31.25, -1e300, 0.125, std::numeric_limits<double>::infinity(),
                                 ValidationReason::ll_rmse};
  const ValidationCheck broken{28, -31.25, std::numeric_limits<double>::quiet_NaN(), 0.125,
                               std::numeric_limits<double>::quiet_NaN(), ValidationReason::ll_rmse};
  const ValidationCheck accepted{56, 12.5, 13.0, 0.25, 0.2, ValidationReason::accepted};
  store.add_curves(id, {point(1, Phase::wake), point(2, Phase::validate, rejected),
                        point(3, Phase::validate, broken), point(4, Phase::validate, accepted)});
  const auto all = store.curves(id, 0, 100);
  REQUIRE(all.size() == 4);
  CHECK_FALSE(all[0].row.point.validation.has_value());
  REQUIRE(all[1].row.point.validation.has_value());
  check_same(*all[1].row.point.validation, rejected);
  REQUIRE(all[2].row.point.validation.has_value());
  CHECK(std::isnan(all[2].row.point.validation->ll_after));  // NaN is stored as NULL and read back as NaN
  CHECK(std::isnan(all[2].row.point.validation->rmse_after));
  CHECK(all[2].row.point.validation->reason == ValidationReason::ll_rmse);
  REQUIRE(all[3].row.point.validation.has_value());
  check_same(*all[3].row.point.validation, accepted);
}

TEST_CASE("a version-3 store is migrated: its curves kept, without validation figures") {
  TempDir dir;
  { const Store current(dir.str()); }
  {
    // The store as version 3 left it, with one run's curves.
    wsmoe::server::Database db((dir.path() / "wsmoe.sqlite").string());
    db.exec(kToSchemaVersion3);
    db.exec(R"sql(
      INSERT INTO runs (config, status, created) VALUES ('{"trials":1}', 'finished', '2024-01-01T00:00:00.000Z');
      INSERT INTO curves VALUES (1, 1, 0, 0, 1, 'wake', 1, 3, -10.5, 0.5, NULL);
      INSERT INTO curves VALUES (1, 2, 0, 1, 1, 'validate', 1, 3, -10.0, 0.4, 0);
      PRAGMA user_version = 3;
    )sql");
  }
  Store store(dir.str());
  const auto old = store.curves(1, 0, 100);
  REQUIRE(old.size() == 2);
  CHECK(old[1].row.point.phase == Phase::validate);
  CHECK(old[1].row.point.accepted == 0);
  CHECK(old[1].row.point.ll == -10.0);
  CHECK_FALSE(old[0].row.point.validation.has_value());
  CHECK_FALSE(old[1].row.point.validation.has_value());  // no figures were recorded then
  const json served = wsmoe::server::curve_to_json(old[1]);
  for (const std::string& field : wsmoe::validation_columns()) CHECK(served.at(field).is_null());
  // new rows of the migrated store keep their figures
  const ValidationCheck check{10, -5.0, -4.0, 1.0, 2.0, ValidationReason::rmse};
  store.add_curves(1, {point(3, Phase::validate, check)});
  const auto now = store.curves(1, 2, 100);
  REQUIRE(now.size() == 1);
  REQUIRE(now[0].row.point.validation.has_value());
  check_same(*now[0].row.point.validation, check);
}

TEST_CASE("a curve point's JSON: the figures per point on validate rows, null on the others") {
  const ValidationCheck check{20, -30.0, -20.0, 0.5, 500.0, ValidationReason::rmse};
  const json validate = wsmoe::server::curve_to_json(point(7, Phase::validate, check));
  CHECK(validate.at("accepted") == 0);
  CHECK(validate.at("val_points") == 20);
  CHECK(validate.at("val_mean_ll_before") == -1.5);
  CHECK(validate.at("val_mean_ll_after") == -1.0);
  CHECK(validate.at("val_rmse_before") == 0.5);
  CHECK(validate.at("val_rmse_after") == 500.0);
  CHECK(validate.at("reason") == "rmse");
  const ValidationCheck infinite{20, -30.0, -std::numeric_limits<double>::infinity(), 0.5,
                                 std::numeric_limits<double>::quiet_NaN(), ValidationReason::ll_rmse};
  const json broken = wsmoe::server::curve_to_json(point(8, Phase::validate, infinite));
  CHECK(broken.at("val_mean_ll_after") == "-inf");  // number_to_json's text for what JSON cannot hold
  CHECK(broken.at("val_rmse_after") == "nan");
  const json wake = wsmoe::server::curve_to_json(point(6, Phase::wake));
  CHECK(wake.at("accepted").is_null());
  for (const std::string& field : wsmoe::validation_columns()) CHECK(wake.at(field).is_null());
}

TEST_CASE("a run's curves and curve events carry each validate row's figures and reason") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const auto id = start_run(client, holdout_run());
  wait_until_finished(client, id);
  const json points = body_of(client.Get("/api/runs/" + std::to_string(id) + "/curves")).at("points");
  int validate_rows = 0;
  for (const json& p : points) {
    INFO(p.dump());
    if (p.at("phase") != "validate") {
      CHECK(p.at("reason").is_null());
      continue;
    }
    ++validate_rows;
    CHECK(p.at("val_points") == 56);  // round(0.2 · 280) of each day's 280 points
    CHECK(p.at("val_mean_ll_before").is_number());
    CHECK(p.at("val_rmse_after").is_number());
    const std::string reason = p.at("reason");
    CHECK((reason == "accepted") == (p.at("accepted") == 1));
  }
  CHECK(validate_rows >= 2);  // one night per day at least
  const StreamResult stream = read_events(server.port(), id);
  const auto curves = named(stream.events, "curve");
  REQUIRE(curves.size() == points.size());
  for (std::size_t i = 0; i < curves.size(); ++i) CHECK(json::parse(curves[i].data) == points[i]);
  // curves.csv: the same columns appended, the same reasons
  const auto csv = client.Get("/api/runs/" + std::to_string(id) + "/curves.csv");
  REQUIRE(csv);
  CHECK(csv->body.substr(0, csv->body.find('\n')) ==
        "trial,step,day,phase,iteration,model_size,ll,rmse,accepted,val_points,val_mean_ll_before,"
        "val_mean_ll_after,val_rmse_before,val_rmse_after,reason");
}
