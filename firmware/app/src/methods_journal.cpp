// SPDX-License-Identifier: Apache-2.0
// journal.*: the durable record of every measurement.
#include <algorithm>
#include <array>
#include <boost/asio/awaitable.hpp>

#include "tachy/app/methods.hpp"
#include "tachy/app/session.hpp"
#include "tachy/core/journal_export.hpp"
#include "tachy/protocol/params.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using protocol::Outcome;
using protocol::ParamReader;

namespace {

constexpr std::array<std::string_view, 2> kFormats{"csv", "json"};
/// Records per journal.list answer; more are paged with offset.
constexpr std::int64_t kMaxListRecords = 1000;

}  // namespace

void register_journal_methods(MethodTable& methods, Services& services) {
  auto& journal = services.journal;
  methods.add({"journal.list", "journalled measurements {offset?, limit? ≤ 1000}, oldest first", false, true},
              [&journal](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const auto offset = p.optional_integer("offset", 0, std::numeric_limits<std::int64_t>::max());
                const auto limit = p.optional_integer("limit", 1, kMaxListRecords);
                if (auto failure = p.finish()) co_return *failure;
                const auto& records = journal.records();
                const std::size_t begin = std::min<std::size_t>(static_cast<std::size_t>(offset.value_or(0)),
                                                                records.size());
                const std::size_t end =
                    std::min(records.size(), begin + static_cast<std::size_t>(limit.value_or(kMaxListRecords)));
                nlohmann::json out = nlohmann::json::array();
                for (std::size_t i = begin; i < end; ++i) out.push_back(nlohmann::json(core::journal_record_json(records[i])));
                co_return nlohmann::json{{"station", journal.station()},
                                         {"path", journal.path().string()},
                                         {"total", records.size()},
                                         {"offset", begin},
                                         {"records", std::move(out)}};
              });
  methods.add({"journal.export", "the whole journal as text {format: csv|json} → {format, data}", false, true},
              [&journal](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const std::string format = p.enumeration("format", kFormats);
                if (auto failure = p.finish()) co_return *failure;
                const auto& records = journal.records();
                std::string data = format == "csv" ? core::export_csv(records) : core::export_json(records);
                co_return nlohmann::json{{"format", format}, {"records", records.size()}, {"data", std::move(data)}};
              });
}

}  // namespace tachy::app
