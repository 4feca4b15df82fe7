// SPDX-License-Identifier: Apache-2.0
// instrument.model and instrument.model.set: the instrument model the
// controller applies to every reading and aim (core/instrument_model.hpp),
// read back with its origin, and installed from a client's chain. calibrate.dh
// {install: true} installs through the same store (methods_calibrate.cpp).
#include <boost/asio/awaitable.hpp>
#include <string>
#include <string_view>

#include "tachy/app/methods.hpp"
#include "tachy/app/session.hpp"
#include "tachy/app/utc_time.hpp"
#include "tachy/core/instrument_model_document.hpp"
#include "tachy/protocol/json_schema.hpp"
#include "tachy/protocol/params.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using protocol::Outcome;
using protocol::RpcFailure;
namespace s = protocol::schema;

nlohmann::json installed_model_schema() {
  const nlohmann::json origin =
      s::object({{"source", s::one_of_strings({"default", "calibrate.dh", "instrument.model.set"})},
                 {"installed_utc", s::string()},
                 {"residuals", s::any()}},
                {{"job_id", s::integer_from(1)}});
  return s::object({{"format", s::constant(std::string(core::kInstrumentModelFormat))},
                    {"version", s::constant(core::kInstrumentModelDocumentVersion)},
                    {"id", s::string()},
                    {"kind", s::one_of_strings({"identity", "dh"})},
                    {"origin", origin}},
                   {{"dh", s::any_object()},
                    {"covariance", s::object({{"parameters", s::array(s::string())},
                                              {"matrix", s::array(s::array(s::number()))},
                                              {"sigma0_m", s::number()},
                                              {"degrees_of_freedom", s::integer_from(1)}})},
                    {"file", s::string()}});
}

nlohmann::json installed_model_json(const InstrumentModelStore& store) {
  nlohmann::json out = core::model_document(*store.current());
  out["file"] = store.path().string();
  return out;
}

RpcFailure install_failure(const std::string& error) {
  return RpcFailure::app(protocol::AppError::bad_file,
                         "the instrument model was not installed: " + error + "; the previous model stays in force");
}

void register_model_methods(MethodTable& methods, Services& services) {
  auto& store = services.models;
  auto& controller = services.controller;
  methods
      .add({"instrument.model",
            "the instrument model applied to every reading and aim: {id, kind: identity|dh, dh?, covariance?, origin: "
            "{source, job_id?, installed_utc, residuals}, file}",
            false, true, true},
           {s::no_params(), installed_model_schema()},
           [&store](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
             protocol::ParamReader p{params};
             if (auto failure = p.finish()) co_return *failure;
             co_return installed_model_json(store);
           });
  methods
      .add({"instrument.model.set",
            "install an instrument model {kind: identity|dh, dh?: {links, base, edm_tool, camera_tool}, covariance?} "
            "(the dh and covariance objects as instrument.model reports them); persisted, applied to later readings",
            true, true},
           {s::object({{"kind", s::one_of_strings({"identity", "dh"})}},
                      {{"dh", s::any_object()}, {"covariance", s::any_object()}}),
            installed_model_schema()},
           [&store, &controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
             // Read by hand: the dh object is checked whole by its own
             // parser, which names the offending field.
             if (!params.is_object()) co_return protocol::invalid_param("kind", "params must be an object");
             for (const auto& [key, value] : params.items()) {
               if (key != "kind" && key != "dh" && key != "covariance") {
                 co_return protocol::invalid_param(key, "unknown param");
               }
             }
             const auto kind = params.find("kind");
             if (kind == params.end() || !kind->is_string() || (*kind != "identity" && *kind != "dh")) {
               co_return protocol::invalid_param("kind", "expected \"identity\" or \"dh\"");
             }
             core::ModelOrigin origin;
             origin.source = "instrument.model.set";
             origin.installed_utc = utc_now_iso8601();
             core::InstalledModel model = core::identity_model();
             const auto dh = params.find("dh");
             const auto covariance = params.find("covariance");
             if (*kind == "identity") {
               if (dh != params.end()) co_return protocol::invalid_param("dh", "kind identity takes no dh");
               if (covariance != params.end()) {
                 co_return protocol::invalid_param("covariance", "kind identity takes no covariance");
               }
               model.origin = origin;
             } else {
               if (dh == params.end()) co_return protocol::invalid_param("dh", "kind dh needs the dh chain");
               auto chain = core::dh_chain_from_json(*dh);
               if (auto* error = std::get_if<std::string>(&chain)) co_return protocol::invalid_param("dh", *error);
               std::optional<core::ParameterCovariance> parameters;
               if (covariance != params.end()) {
                 auto parsed = core::parameter_covariance_from_json(*covariance);
                 if (auto* error = std::get_if<std::string>(&parsed)) {
                   co_return protocol::invalid_param("covariance", *error);
                 }
                 parameters = std::get<core::ParameterCovariance>(std::move(parsed));
               }
               model =
                   core::installed_chain(std::get<geometry::DhModel>(std::move(chain)), origin, std::move(parameters));
             }
             if (auto error = store.install(std::move(model))) co_return install_failure(*error);
             controller.set_instrument_model(store.current());
             co_return installed_model_json(store);
           });
}

}  // namespace tachy::app
