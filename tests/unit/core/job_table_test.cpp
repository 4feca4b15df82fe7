// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/job_table.hpp"

#include <doctest/doctest.h>

using namespace tachy::core;

TEST_CASE("jobs run one at a time in the order they were queued") {
  JobTable table;
  const auto a = table.enqueue("scan.circle", {{"points", 40}}, 40);
  const auto b = table.enqueue("scan.grid", nlohmann::json::object(), 10);
  REQUIRE(a);
  REQUIRE(b);
  CHECK(*a != *b);
  CHECK(table.start_next() == a);
  CHECK(table.start_next() == std::nullopt);  // one runs already
  CHECK(table.find(*b)->state == JobState::queued);
  table.progress(*a, 5, 2.5);
  CHECK(job_status_json(*table.find(*a))["step"] == 5);
  table.finish(*a, JobState::done, {{"points", nlohmann::json::array()}});
  CHECK(table.find(*a)->state == JobState::done);
  CHECK(table.running() == std::nullopt);
  CHECK(table.start_next() == b);
}

TEST_CASE("a finished job stays finished") {
  JobTable table;
  const auto a = *table.enqueue("scan.points", nlohmann::json::object(), 3);
  table.start_next();
  table.finish(a, JobState::cancelled, nlohmann::json::object(), "cancelled");
  table.finish(a, JobState::done, nlohmann::json::object());
  CHECK(table.find(a)->state == JobState::cancelled);
  CHECK(job_status_json(*table.find(a))["error"]["code"] == "cancelled");
}

TEST_CASE("the queue and the history are bounded") {
  JobTable table;
  for (std::size_t i = 0; i < JobTable::kMaxQueuedJobs; ++i) REQUIRE(table.enqueue("scan.grid", {}, 1));
  CHECK_FALSE(table.enqueue("scan.grid", {}, 1));
  CHECK(table.cancel_all_queued().size() == JobTable::kMaxQueuedJobs);
  for (std::size_t i = 0; i < JobTable::kMaxFinishedJobs + 10; ++i) {
    const auto id = *table.enqueue("scan.grid", {}, 1);
    table.start_next();
    table.finish(id, JobState::done, {});
  }
  CHECK(table.list().size() == JobTable::kMaxFinishedJobs);
  CHECK(table.find(1) == nullptr);  // the oldest were forgotten
}

TEST_CASE("cancel_queued only touches queued jobs") {
  JobTable table;
  const auto a = *table.enqueue("scan.grid", {}, 1);
  const auto b = *table.enqueue("scan.grid", {}, 1);
  table.start_next();
  CHECK_FALSE(table.cancel_queued(a));  // running: the shell must stop it
  CHECK(table.cancel_queued(b));
  CHECK(table.find(b)->state == JobState::cancelled);
  CHECK_FALSE(table.cancel_queued(999));
}
