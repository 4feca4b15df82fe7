// SPDX-License-Identifier: Apache-2.0
// sim.*: the simulated instrument's ground truth and fault injection. These
// methods exist only on the simulator; a real instrument has no truth to tell.
#include <array>
#include <boost/asio/awaitable.hpp>

#include "tachy/app/methods.hpp"
#include "tachy/app/session.hpp"
#include "tachy/core/registration_types.hpp"
#include "tachy/protocol/params.hpp"
#include "tachy/sim/scene.hpp"
#include "tachy/sim/sim_instrument.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using protocol::Outcome;
using protocol::ParamReader;

namespace {

nlohmann::json xyz(const Eigen::Vector3d& p) { return {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}; }

constexpr std::array<std::string_view, 4> kFaults{"none", "stop_answering", "motor_error", "link_down"};

}  // namespace

void register_sim_methods(MethodTable& methods, Services& services) {
  if (services.sim == nullptr) return;
  sim::SimInstrument& simulator = *services.sim;
  methods.add({"sim.truth",
               "simulator only: true station pose and pointing, the scene's named corners and planes (world frame)",
               false, true},
              [&simulator](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                const auto& station = simulator.true_station();
                const auto pointing = simulator.true_pointing();
                const auto& scene = simulator.scene();
                nlohmann::json corners = nlohmann::json::array();
                for (const auto& c : scene.corners) {
                  corners.push_back({{"name", c.name}, {"point", xyz(c.p_world)}, {"description", c.description}});
                }
                nlohmann::json planes = nlohmann::json::array();
                for (const auto& pl : scene.planes) {
                  planes.push_back({{"name", pl.name},
                                    {"normal", xyz(pl.normal)},
                                    {"offset_m", pl.offset_m},
                                    {"description", pl.description}});
                }
                co_return nlohmann::json{
                    {"scene", scene.name},
                    {"profile", simulator.profile().name},
                    {"station",
                     {{"position", xyz(station.position_world)},
                      {"heading_rad", station.heading_rad},
                      {"tilt_x_rad", station.tilt_x_rad},
                      {"tilt_y_rad", station.tilt_y_rad},
                      // The true T_world_instrument in the form registration reports its estimate.
                      {"pose", core::pose_json(sim::world_from_instrument(station))}}},
                    {"pointing", {{"hz", pointing.hz_rad}, {"v", pointing.v_rad}}},
                    {"laser_on", simulator.laser_on()},
                    {"corners", std::move(corners)},
                    {"planes", std::move(planes)}};
              });
  methods.add({"sim.fault",
               "simulator only: inject a fault {fault: none|stop_answering|motor_error|link_down}", true, true},
              [&simulator](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const std::string fault = p.enumeration("fault", kFaults);
                if (auto failure = p.finish()) co_return *failure;
                sim::SimFault value = sim::SimFault::none;
                if (fault == "stop_answering") value = sim::SimFault::stop_answering;
                if (fault == "motor_error") value = sim::SimFault::motor_error;
                if (fault == "link_down") value = sim::SimFault::link_down;
                simulator.inject_fault(value);
                co_return nlohmann::json{{"fault", fault}};
              });
}

}  // namespace tachy::app
