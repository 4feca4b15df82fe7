// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/shot_recorder.hpp"

#include "tachy/app/instrument_json.hpp"
#include "tachy/app/log.hpp"
#include "tachy/app/utc_time.hpp"

namespace tachy::app {

using protocol::AppError;
using protocol::RpcFailure;

std::variant<RecordedShot, RpcFailure> ShotRecorder::record(const hal::Measurement& m,
                                                            const std::optional<ShotOrigin>& origin) {
  core::JournalContext context;
  context.time_utc = utc_now_iso8601();
  context.station = station_;
  if (origin) {
    context.job_id = origin->job_id;
    context.job_kind = origin->job_kind;
  }
  context.T_cad_instrument = T_cad_instrument_;
  context.model = &model_->model;
  context.model_id = model_->id;
  RecordedShot shot{m, core::journal_record_from_measurement(m, context),
                    core::model_point_covariance(*model_, {m.hz_rad, m.v_rad, m.distance_m})};
  auto appended = journal_(shot.record);
  if (const auto* error = std::get_if<std::string>(&appended)) {
    log_error("journal: {}", *error);
    return RpcFailure::app(AppError::journal_error,
                           "the measurement could not be journalled, so it is not reported: " + *error);
  }
  shot.record.id = std::get<std::uint64_t>(appended);
  events_.publish(Topic::measurements, shot_json(shot));
  return shot;
}

}  // namespace tachy::app
