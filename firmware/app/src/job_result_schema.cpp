// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/job_result_schema.hpp"

#include <string>
#include <utility>
#include <vector>

#include "tachy/app/protocol_shapes.hpp"
#include "tachy/protocol/json_schema.hpp"

namespace tachy::app {
namespace {

using nlohmann::json;
namespace s = protocol::schema;

json numbers() { return s::array(s::number()); }
json counts() { return s::array(s::integer_from(0)); }
json matrix() { return s::array(numbers()); }

/// One job kind: the members every job.result has, then the kind's own.
struct KindShape {
  const char* kind;
  s::Members members;           ///< present once the job is done
  s::Members optional_members;  ///< present where the result has them
};

/// A scan's points, one job.result page of them (scan_result.hpp): a
/// journalled shot with its index in the path, a miss with its error, or a
/// shot whose record the daemon no longer holds in memory.
json scan_point_schema() {
  const json measured = measurement_schema({{"index", s::integer_from(0)}, {"instrument_time_s", s::number()}});
  const json missed = s::object(
      {{"index", s::integer_from(0)}, {"hz", s::number()}, {"v", s::number()}, {"error", s::ref(shape::kJobError)}});
  const json not_in_memory = s::object({{"id", s::integer_from(1)},
                                        {"record_in_memory", s::constant(false)},
                                        {"index", s::integer_from(0)},
                                        {"instrument_time_s", s::number()}});
  return s::any_of({measured, missed, not_in_memory});
}

s::Members scan_members(s::Members own) {
  s::Members members{{"planned", s::integer_from(0)},
                     {"points", s::array(scan_point_schema())},
                     {"points_total", s::integer_from(0)},
                     {"points_offset", s::integer_from(0)}};
  for (auto& member : own) members.push_back(std::move(member));
  return members;
}

json frame_schema() {
  return s::object({{"origin", numbers()}, {"x_axis", numbers()}, {"y_axis", numbers()}, {"z_axis", numbers()}});
}

json rigid_transform_schema() {
  return s::object(
      {{"alpha_rad", s::number()}, {"beta_rad", s::number()}, {"gamma_rad", s::number()}, {"t_m", numbers()}});
}

json dof_schema() { return s::one_of_strings({"4dof", "6dof"}); }

std::vector<KindShape> kind_shapes() {
  const json xyz = s::ref(shape::kXyz);
  const json integrity = s::ref(shape::kIntegrity);
  const json pose = s::ref(shape::kPose);
  const json corner_measurement = s::object({{"role", s::string()},
                                             {"aimed", s::ref(shape::kAngles)},
                                             {"measurement", s::nullable(s::ref(shape::kMeasurement))}});
  const json corner_target = s::object({{"hz", s::number()}, {"v", s::number()}}, {{"pixel", numbers()}});
  // calibration_result_json: cross_validation is null without validation samples.
  const json stage_errors =
      s::object({{"estimation", s::any_object()}, {"cross_validation", s::nullable(s::any_object())}});
  // core/calibration_covariance.hpp; null when there are too few residuals.
  const json parameter_covariance = s::object({{"parameters", s::array(s::string())},
                                               {"matrix", matrix()},
                                               {"sigma0_m", s::number()},
                                               {"degrees_of_freedom", s::integer_from(1)}});
  const json refinement = s::object({{"parameters", s::integer_from(0)},
                                     {"rank", s::integer_from(0)},
                                     {"unidentifiable", s::array(s::string())},
                                     {"at_bound", s::array(s::string())},
                                     {"iterations", s::integer_from(0)},
                                     {"function_evaluations", s::integer_from(0)},
                                     {"status", s::string()},
                                     {"converged", s::boolean()},
                                     {"initial_rms_m", s::number()},
                                     {"final_rms_m", s::number()},
                                     {"covariance", s::nullable(parameter_covariance)}});
  const json dh_link =
      s::object({{"alpha", s::number()}, {"a", s::number()}, {"gamma_offset", s::number()}, {"d", s::number()}});
  const json refine_sample = s::object({{"point", numbers()},
                                        {"point_cad", numbers()},
                                        {"polygon", s::integer_from(0)},
                                        {"rejected", s::boolean()},
                                        {"residual_m", s::number()},
                                        {"target_cad", numbers()},
                                        {"weight", s::number()}});
  const json pose_uncertainty = s::object({{"covariance", matrix()},
                                           {"heading_sigma_rad", s::number()},
                                           {"parameters", s::array(s::string())},
                                           {"position_sigma_m", numbers()},
                                           {"rotation_sigma_rad", numbers()},
                                           {"sigma0_m", s::number()}});
  const json measured_plane = s::object({{"inliers", s::integer_from(0)}, {"normal", numbers()}, {"point", numbers()}});

  return {
      {"scan.circle", scan_members({{"center", s::ref(shape::kAngles)}, {"radius_rad", s::number()}}), {}},
      {"scan.points",
       scan_members({{"order", s::one_of_strings({"given", "tsp"})}}),
       {{"target_order", counts()}, {"planned_slew_s", s::number()}, {"given_order_slew_s", s::number()}}},
      {"scan.grid", scan_members({}), {}},
      {"corner.measure",
       {{"method", s::string()},
        {"point", xyz},
        {"sigma_m", s::number()},
        {"covariance", matrix()},
        {"residuals", numbers()},
        {"support_indices", counts()},
        {"outlier_indices", counts()},
        {"support_distance_m", s::number()},
        {"target", corner_target},
        {"measurements", s::array(corner_measurement)},
        {"integrity", integrity}},
       {{"uncorrected_point", xyz}, {"face", s::string()}, {"point_cad", xyz}}},
      {"register.points",
       {{"pose", pose},
        {"dof", dof_schema()},
        {"residuals_m", numbers()},
        {"rms_m", s::number()},
        {"integrity", integrity},
        {"measurement_ids", counts()}},
       {}},
      {"register.corner",
       {{"cad_corner", frame_schema()},
        {"cad_polygons", counts()},
        {"corner_fit_rms_m", s::number()},
        {"diagnostics", s::described(s::any_object(), "the corner estimation's internals, for study")},
        {"dof", dof_schema()},
        {"frame_match_pose", pose},
        {"integrity", integrity},
        {"measured_corner", frame_schema()},
        {"measured_planes", s::array(measured_plane)},
        {"measured_points", s::integer_from(0)},
        {"measurement_ids", counts()},
        {"missed_points", s::integer_from(0)},
        {"pose", pose},
        {"votes_negative", counts()},
        {"votes_positive", counts()}},
       {}},
      {"register.refine",
       {{"attempts", s::array(s::any_object())},
        {"candidates", s::integer_from(0)},
        {"change_from_initial", s::object({{"rotation_rad", s::number()}, {"translation_m", s::number()}})},
        {"converged", s::boolean()},
        {"dof", dof_schema()},
        {"given_order_slew_s", s::number()},
        {"integrity", integrity},
        {"iterations", s::integer_from(0)},
        {"last_step_sigmas", s::number()},
        {"measurement_ids", counts()},
        {"missed", s::integer_from(0)},
        {"planned", s::integer_from(0)},
        {"planned_slew_s", s::number()},
        {"pose", pose},
        {"rejected", s::integer_from(0)},
        {"replacements", s::integer_from(0)},
        {"rms_m", s::number()},
        {"robust_scale_m", s::number()},
        {"samples", s::array(refine_sample)},
        {"uncertainty", pose_uncertainty},
        {"visible_polygons", s::integer_from(0)}},
       {}},
      {"calibrate.dh",
       {{"base", rigid_transform_schema()},
        {"compute_s", s::number()},
        {"dh", s::array(dh_link)},
        {"errors", s::object({{"greedy", stage_errors}, {"refined", stage_errors}})},
        {"instrument_model", s::described(s::any_object(), "the model document instrument.model.set takes")},
        {"integrity", integrity},
        {"ip_source", s::string()},
        {"refinement", refinement},
        {"samples", s::object({{"estimation", s::integer_from(0)}, {"cross_validation", s::integer_from(0)}})},
        {"tool_cam", rigid_transform_schema()},
        {"tool_edm", rigid_transform_schema()}},
       {{"installed_model", s::object({{"id", s::string()}, {"file", s::string()}})}}},
  };
}

s::Members common_members(const char* kind, json state) {
  return {{"job_id", s::integer_from(1)}, {"kind", s::constant(kind)}, {"state", std::move(state)}};
}

s::Members joined(s::Members a, const s::Members& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// A result dropped to keep retained results bounded (core/job_table.hpp).
json evicted_result_schema() {
  return s::object({{"job_id", s::integer_from(1)},
                    {"kind", s::string()},
                    {"state", s::one_of_strings({"done", "failed", "cancelled"})},
                    {"evicted", s::constant(true)},
                    {"evicted_bytes", s::integer_from(0)},
                    {"reason", s::string()}},
                   {{"error", s::ref(shape::kJobError)}});
}

}  // namespace

json job_result_schema() {
  const s::Members paging{{"next_offset", s::integer_from(1)}};
  std::vector<json> shapes;
  for (const KindShape& k : kind_shapes()) {
    // Done: every member of the kind.
    shapes.push_back(
        s::object(joined(joined(common_members(k.kind, s::constant("done")), {{"instrument_time_s", s::number()}}),
                         k.members),
                  joined(k.optional_members, paging)));
    // Failed or cancelled: the error, and what the job had when it ended (a
    // job cancelled before it started has nothing, not even its time).
    shapes.push_back(s::object(joined(common_members(k.kind, s::one_of_strings({"failed", "cancelled"})),
                                      {{"error", s::ref(shape::kJobError)}}),
                               joined(joined(joined(k.members, k.optional_members), paging),
                                      {{"instrument_time_s", s::number()}, {"error_data", s::any_object()}})));
  }
  shapes.push_back(evicted_result_schema());
  return s::described(s::any_of(std::move(shapes)),
                      "one shape per job kind (`kind`): a done job has every member of its kind, a failed or "
                      "cancelled one the error and those members it had when it ended; an evicted result says so");
}

}  // namespace tachy::app
