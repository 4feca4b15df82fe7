// SPDX-License-Identifier: Apache-2.0
// The load generator of tachy-lab bench's protocol figures: many TCP clients
// on one thread, each with one request in flight, timing every round trip.
//
// It uses plain non-blocking sockets on one epoll set rather than Asio
// coroutines, so that its own cost per round trip is little more than the
// send and the receive. On a machine with two cores the clients share the
// CPU with the server under test; with coroutine clients (about 10 µs of
// client work per round trip) the clients, not the server, were what a bare
// responder's figures measured.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tachy::lab {

struct LoadResult {
  std::vector<double> latencies_s;  ///< of the answers without "error", sorted
  std::size_t errors = 0;           ///< error answers (counted, not timed)
  double wall_s = 0.0;
  /// Nearest-rank percentile of the latencies (p in [0, 1]); needs one.
  double percentile(double p) const;
  /// Timed answers per second of wall time.
  double throughput() const;
};

struct LoadPlan {
  std::uint16_t port = 0;  ///< on 127.0.0.1
  std::string method;      ///< called without params
  std::size_t clients = 1;
  std::size_t requests = 1;  ///< timed calls per client, after kWarmupRequests untimed ones
  /// Zero: each client sends its next request as soon as the answer is in.
  /// Otherwise one request per period, client i's first at i·period/clients;
  /// a late answer delays the next request, the schedule does not catch up.
  std::chrono::steady_clock::duration period{0};
  std::chrono::seconds timeout{120};  ///< for the whole run
};

inline constexpr std::size_t kWarmupRequests = 5;  // connection set-up, first allocations

/// Runs the plan; throws std::runtime_error when a connection fails, closes
/// or the run outlasts its timeout, and when no call succeeded.
LoadResult run_load(const LoadPlan& plan);

}  // namespace tachy::lab
