// SPDX-License-Identifier: Apache-2.0
// instrument.*: identity, angles, positioning, EDM shots, laser, stop.
#include <array>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <memory>
#include <string>
#include <string_view>

#include "tachy/app/instrument_info_json.hpp"
#include "tachy/app/methods.hpp"
#include "tachy/app/protocol_shapes.hpp"
#include "tachy/app/session.hpp"
#include "tachy/app/two_face_shot.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/hal/png.hpp"
#include "tachy/protocol/base64.hpp"
#include "tachy/protocol/json_schema.hpp"
#include "tachy/protocol/params.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using protocol::Outcome;
using protocol::ParamReader;
using protocol::RpcFailure;
namespace s = protocol::schema;

constexpr std::array<std::string_view, 4> kEdmModeNames{"standard", "fast", "tracking", "average"};

hal::EdmMode read_edm_mode(ParamReader& p, std::string_view field) {
  const auto name = p.optional_enumeration(field, kEdmModeNames);
  return name ? hal::edm_mode_from_string(*name).value_or(hal::EdmMode::standard) : hal::EdmMode::standard;
}

namespace {

/// A capture's PNG and base64 text, made on `pool` (an 8192² image takes
/// seconds); the awaiting coroutine resumes on its own executor. Not a
/// coroutine itself, so no frame of it holds the lambda's type.
asio::awaitable<std::string> encode_on(asio::thread_pool& pool, std::shared_ptr<const hal::CameraImage> image) {
  return asio::co_spawn(
      pool,
      [image = std::move(image)]() -> asio::awaitable<std::string> {
        co_return protocol::base64_encode(hal::encode_png(*image));
      },
      asio::use_awaitable);
}

}  // namespace

void register_instrument_methods(MethodTable& methods, Services& services) {
  auto& controller = services.controller;
  auto encoder = std::make_shared<asio::thread_pool>(1);
  methods.add({"instrument.info", "model, serial, firmware and capabilities of the instrument", false, true},
              {s::no_params(), instrument_info_schema()},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                co_return to_outcome(co_await controller.info(), instrument_info_json);
              });
  methods.add({"instrument.angles", "current Hz and V in radians (face I: V in (0, π))", false, true},
              {s::no_params(), s::ref(shape::kAngles)},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                co_return to_outcome(co_await controller.angles(), angles_json);
              });
  // V is the zenith angle of the telescope's circle: face I in [0, π], face
  // II in (π, 2π) (hal/instrument.hpp). A face II direction is aimed in face
  // II, never turned silently into its face I twin: whether two faces were
  // measured is the surveyor's decision.
  methods.add({"instrument.move", "turn to {hz, v} (radians; face I: v in [0, π], face II: v in (π, 2π)) and settle",
               true, true},
              {s::object({{"hz", s::number_in(-geometry::kTwoPi, geometry::kTwoPi)},
                          {"v", s::number_in(0.0, geometry::kTwoPi)}}),
               move_result_schema()},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const double hz = p.number_in("hz", -geometry::kTwoPi, geometry::kTwoPi);
                const double v = p.number_in("v", 0.0, geometry::kTwoPi);
                if (auto failure = p.finish()) co_return *failure;
                co_return to_outcome(co_await controller.move(geometry::wrap_two_pi(hz), v), move_json);
              });
  methods.add({"instrument.change_face",
               "transit the telescope to the other face: (hz, v) -> (hz + pi, 2 pi - v) as the instrument reads it",
               true, true},
              {s::no_params(), move_result_schema()},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                co_return to_outcome(co_await controller.change_face(), move_json);
              });
  methods.add({"instrument.measure",
               "one EDM shot {mode?: standard|fast|tracking|average, faces?: 1|2} → hz, v, d, point (journalled "
               "first); faces 2: a shot in each face, their mean and face difference, back in face I",
               true, true},
              {s::object({},
                         {{"mode", optional_param(edm_mode_schema())}, {"faces", optional_param(s::integer_in(1, 2))}}),
               s::any_of({s::ref(shape::kMeasurement), two_face_measurement_schema()})},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const hal::EdmMode mode = read_edm_mode(p, "mode");
                const auto faces = p.optional_integer("faces", 1, 2);
                if (auto failure = p.finish()) co_return *failure;
                if (faces.value_or(1) == 2)
                  co_return to_outcome(co_await controller.measure_two_faces(mode), two_face_json);
                co_return to_outcome(co_await controller.measure(mode), measure_json);
              });
  methods.add({"instrument.faces.summary",
               "the face I/II differences of this session's two-face measurements {clear?: bool}: count, mean "
               "collimation and index error with standard deviations and standard errors",
               false, true},
              {s::object({}, {{"clear", optional_param(s::boolean())}}), face_summary_schema()},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const bool clear = p.optional_boolean("clear").value_or(false);
                if (auto failure = p.finish()) co_return *failure;
                nlohmann::json out = face_summary_json(controller.face_summary());
                if (clear) controller.clear_face_summary();
                out["cleared"] = clear;
                co_return out;
              });
  methods.add({"instrument.laser", "switch the visible laser pointer {on}", true, true},
              {s::object({{"on", s::boolean()}}), s::object({{"on", s::boolean()}})},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const bool on = p.boolean("on");
                if (auto failure = p.finish()) co_return *failure;
                if (auto failure = co_await controller.laser(on)) co_return std::move(*failure);
                co_return nlohmann::json{{"on", on}};
              });
  methods.add({"instrument.capture",
               "one telescope camera image at the current pointing -> {width_px, height_px, intrinsics, pointing, "
               "format: png, data_base64}",
               false, true},
              {s::no_params(), capture_schema()},
              [&controller, encoder](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                auto captured = co_await controller.capture();
                if (auto* failure = std::get_if<RpcFailure>(&captured)) co_return std::move(*failure);
                auto image = std::make_shared<const hal::CameraImage>(std::get<hal::CameraImage>(std::move(captured)));
                std::string data = co_await encode_on(*encoder, image);
                const auto& k = image->intrinsics;
                co_return nlohmann::json{
                    {"width_px", image->width_px},
                    {"height_px", image->height_px},
                    {"intrinsics",
                     {{"fx_px", k.fx_px}, {"fy_px", k.fy_px}, {"cx_px", k.cx_px}, {"cy_px", k.cy_px},
                      {"width_px", k.width_px}, {"height_px", k.height_px}}},
                    {"pointing", {{"hz", image->pointing.hz_rad}, {"v", image->pointing.v_rad}}},
                    {"format", "png"},
                    {"data_base64", std::move(data)}};
              });
  // Any client may stop the instrument: stopping is a safety function.
  methods.add({"instrument.stop", "stop whatever runs (operation, job, queued jobs) and halt the motors", false, true,
               true},
              {s::no_params(), stop_result_schema()},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                co_return to_outcome(co_await controller.stop(), stop_json);
              });
}

}  // namespace tachy::app
