// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/instrument_model_document.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <stdexcept>

#include "tachy/core/crc32c.hpp"

namespace tachy::core {
namespace {

using Json = nlohmann::json;

Json transform_json(const Eigen::Isometry3d& T) {
  Json rotation = Json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({T.linear()(r, 0), T.linear()(r, 1), T.linear()(r, 2)});
  const Eigen::Vector3d t = T.translation();
  return {{"rotation", rotation}, {"t_m", {t.x(), t.y(), t.z()}}};
}

/// Reads fields of the document, naming the first one that is wrong.
class Reader {
 public:
  const std::string& error() const { return error_; }
  bool ok() const { return error_.empty(); }

  const Json* member(const Json& object, const char* key, const std::string& path) {
    if (!ok()) return nullptr;
    const auto it = object.find(key);
    if (it == object.end()) return fail(path + " is missing");
    return &*it;
  }

  double number(const Json& object, const char* key, const std::string& path) {
    const Json* value = member(object, key, path);
    if (value == nullptr) return 0.0;
    if (!value->is_number() || !std::isfinite(value->get<double>())) {
      fail(path + " is not a finite number");
      return 0.0;
    }
    return value->get<double>();
  }

  /// An array of `n` finite numbers at object[key].
  template <std::size_t N>
  std::array<double, N> numbers(const Json& object, const char* key, const std::string& path) {
    std::array<double, N> out{};
    const Json* value = member(object, key, path);
    if (value == nullptr) return out;
    if (!value->is_array() || value->size() != N) {
      fail(fmt::format("{} is not an array of {} numbers", path, N));
      return out;
    }
    for (std::size_t i = 0; i < N; ++i) {
      const Json& item = (*value)[i];
      if (!item.is_number() || !std::isfinite(item.get<double>())) {
        fail(fmt::format("{}[{}] is not a finite number", path, i));
        return out;
      }
      out[i] = item.get<double>();
    }
    return out;
  }

  Eigen::Isometry3d transform(const Json& dh, const char* key, const std::string& path) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Json* value = member(dh, key, path);
    if (value == nullptr) return T;
    if (!value->is_object()) {
      fail(path + " is not an object {rotation, t_m}");
      return T;
    }
    const Json* rotation = member(*value, "rotation", path + ".rotation");
    if (rotation == nullptr) return T;
    if (!rotation->is_array() || rotation->size() != 3) {
      fail(path + ".rotation is not a 3 × 3 array");
      return T;
    }
    for (std::size_t r = 0; r < 3; ++r) {
      const Json row = Json{{"row", (*rotation)[r]}};
      const auto values = numbers<3>(row, "row", fmt::format("{}.rotation[{}]", path, r));
      for (std::size_t c = 0; c < 3; ++c) T.linear()(static_cast<int>(r), static_cast<int>(c)) = values[c];
    }
    const auto t = numbers<3>(*value, "t_m", path + ".t_m");
    T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return T;
  }

  std::string text(const Json& object, const char* key, const std::string& path) {
    const Json* value = member(object, key, path);
    if (value == nullptr) return {};
    if (!value->is_string()) {
      fail(path + " is not a string");
      return {};
    }
    return value->get<std::string>();
  }

  const Json* fail(std::string message) {
    if (ok()) error_ = std::move(message);
    return nullptr;
  }

 private:
  std::string error_;
};

}  // namespace

InstalledModel identity_model() { return InstalledModel{}; }

InstalledModel installed_chain(geometry::DhModel chain, ModelOrigin origin,
                               std::optional<ParameterCovariance> covariance) {
  if (covariance) {
    if (auto error = check_parameter_covariance(*covariance)) throw std::invalid_argument("installed_chain: " + *error);
  }
  InstalledModel out;
  out.id = chain_id(chain);
  out.model = InstrumentModel(std::move(chain));
  out.origin = std::move(origin);
  out.covariance = std::move(covariance);
  return out;
}

Eigen::Matrix3d model_point_covariance(const InstalledModel& installed, const geometry::Polar& reading) {
  const auto& chain = installed.model.chain();
  if (!chain || !installed.covariance) return Eigen::Matrix3d::Zero();
  return model_point_covariance(*chain, *installed.covariance, reading);
}

Json dh_chain_json(const geometry::DhModel& chain) {
  Json links = Json::array();
  for (const auto& l : chain.links()) {
    links.push_back(
        {{"d_m", l.d_m}, {"gamma_offset_rad", l.gamma_offset_rad}, {"a_m", l.a_m}, {"alpha_rad", l.alpha_rad}});
  }
  return {{"links", links},
          {"base", transform_json(chain.T_base_frame1())},
          {"edm_tool", transform_json(chain.T_frame3_edm())},
          {"camera_tool", transform_json(chain.T_frame3_cam())}};
}

std::variant<geometry::DhModel, std::string> dh_chain_from_json(const Json& dh) {
  if (!dh.is_object()) return std::string("dh is not an object {links, base, edm_tool, camera_tool}");
  Reader read;
  std::array<geometry::DhLink, 2> links{};
  if (const Json* list = read.member(dh, "links", "dh.links")) {
    if (!list->is_array() || list->size() != 2) {
      read.fail("dh.links is not an array of 2 links");
    } else {
      for (std::size_t i = 0; i < 2; ++i) {
        const Json& link = (*list)[i];
        const std::string path = fmt::format("dh.links[{}]", i);
        if (!link.is_object()) {
          read.fail(path + " is not an object {d_m, gamma_offset_rad, a_m, alpha_rad}");
          break;
        }
        links[i].d_m = read.number(link, "d_m", path + ".d_m");
        links[i].gamma_offset_rad = read.number(link, "gamma_offset_rad", path + ".gamma_offset_rad");
        links[i].a_m = read.number(link, "a_m", path + ".a_m");
        links[i].alpha_rad = read.number(link, "alpha_rad", path + ".alpha_rad");
      }
    }
  }
  const Eigen::Isometry3d base = read.transform(dh, "base", "dh.base");
  const Eigen::Isometry3d edm = read.transform(dh, "edm_tool", "dh.edm_tool");
  const Eigen::Isometry3d cam = read.transform(dh, "camera_tool", "dh.camera_tool");
  if (!read.ok()) return read.error();
  try {
    return geometry::DhModel(links, base, edm, cam);
  } catch (const std::invalid_argument& e) {
    return std::string("dh: ") + e.what();
  }
}

std::string chain_id(const geometry::DhModel& chain) {
  return fmt::format("dh-{:08x}", crc32c(dh_chain_json(chain).dump()));
}

Json model_document(const InstalledModel& installed) {
  Json origin = {{"source", installed.origin.source},
                 {"installed_utc", installed.origin.installed_utc},
                 {"residuals", installed.origin.residuals}};
  if (installed.origin.job_id) origin["job_id"] = *installed.origin.job_id;
  Json out = {{"format", kInstrumentModelFormat},
              {"version", kInstrumentModelDocumentVersion},
              {"id", installed.id},
              {"kind", installed.model.is_identity() ? "identity" : "dh"},
              {"origin", origin}};
  if (const auto& chain = installed.model.chain()) out["dh"] = dh_chain_json(*chain);
  if (installed.covariance) out["covariance"] = parameter_covariance_json(*installed.covariance);
  return out;
}

std::variant<InstalledModel, std::string> parse_model_document(std::string_view text) {
  if (text.size() > kMaxInstrumentModelDocumentBytes) {
    return fmt::format("{} bytes is longer than a model document can be ({} bytes)", text.size(),
                       kMaxInstrumentModelDocumentBytes);
  }
  const Json document = Json::parse(text, nullptr, false);
  if (document.is_discarded()) return std::string("not valid JSON (truncated or damaged)");
  if (!document.is_object()) return std::string("not a JSON object");
  Reader read;
  const std::string format = read.text(document, "format", "format");
  if (read.ok() && format != kInstrumentModelFormat) {
    return fmt::format("format is \"{}\", not \"{}\"", format, kInstrumentModelFormat);
  }
  std::int64_t version_number = 0;
  if (const Json* version = read.member(document, "version", "version")) {
    if (version->is_number_integer()) version_number = version->get<std::int64_t>();
    if (version_number < kOldestInstrumentModelDocumentVersion || version_number > kInstrumentModelDocumentVersion) {
      return fmt::format("version {} is not one this firmware reads ({} to {})", version->dump(),
                         kOldestInstrumentModelDocumentVersion, kInstrumentModelDocumentVersion);
    }
  }
  const std::string id = read.text(document, "id", "id");
  const std::string kind = read.text(document, "kind", "kind");
  InstalledModel out;
  if (const Json* origin = read.member(document, "origin", "origin")) {
    if (!origin->is_object()) {
      read.fail("origin is not an object");
    } else {
      out.origin.source = read.text(*origin, "source", "origin.source");
      out.origin.installed_utc = read.text(*origin, "installed_utc", "origin.installed_utc");
      if (const auto job = origin->find("job_id"); job != origin->end()) {
        if (!job->is_number_unsigned()) {
          read.fail("origin.job_id is not an unsigned integer");
        } else {
          out.origin.job_id = job->get<std::uint64_t>();
        }
      }
      if (const auto residuals = origin->find("residuals"); residuals != origin->end())
        out.origin.residuals = *residuals;
    }
  }
  if (!read.ok()) return read.error();
  const auto covariance = document.find("covariance");
  if (covariance != document.end() && version_number < 2) {
    return fmt::format("covariance is not part of a version {} document", version_number);
  }
  if (kind == "identity") {
    if (id != "identity") return fmt::format("id \"{}\" does not match kind identity", id);
    if (document.contains("dh")) return std::string("kind identity carries no dh");
    if (covariance != document.end()) return std::string("kind identity carries no covariance");
    out.id = id;
    return out;
  }
  if (kind != "dh") return fmt::format("kind \"{}\" is neither \"identity\" nor \"dh\"", kind);
  const auto dh = document.find("dh");
  if (dh == document.end()) return std::string("dh is missing");
  auto chain = dh_chain_from_json(*dh);
  if (auto* error = std::get_if<std::string>(&chain)) return *error;
  const std::string expected = chain_id(std::get<geometry::DhModel>(chain));
  if (id != expected) {
    return fmt::format(
        "id \"{}\" does not match the chain it names (its content gives \"{}\"): the file was changed "
        "or damaged",
        id, expected);
  }
  if (covariance != document.end()) {
    auto parsed = parameter_covariance_from_json(*covariance);
    if (auto* error = std::get_if<std::string>(&parsed)) return *error;
    out.covariance = std::get<ParameterCovariance>(std::move(parsed));
  }
  out.id = id;
  out.model = InstrumentModel(std::get<geometry::DhModel>(std::move(chain)));
  return out;
}

}  // namespace tachy::core
