// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/integrity.hpp"

#include <fmt/format.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <stdexcept>

namespace tachy::core {

bool IntegrityCheck::passed() const {
  if (std::isnan(value) || std::isnan(limit)) return false;
  return bound == CheckBound::at_most ? value <= limit : value >= limit;
}

bool Integrity::check(std::string name, double value, CheckBound bound, double limit, std::string unit,
                      std::string basis) {
  checks_.push_back({std::move(name), value, limit, bound, std::move(unit), std::move(basis)});
  return checks_.back().passed();
}

void Integrity::merge(const Integrity& other, std::string_view prefix) {
  for (IntegrityCheck c : other.checks_) {
    c.name = std::string(prefix) + c.name;
    checks_.push_back(std::move(c));
  }
}

bool Integrity::good() const {
  for (const auto& c : checks_) {
    if (!c.passed()) return false;
  }
  return true;
}

std::vector<const IntegrityCheck*> Integrity::failures() const {
  std::vector<const IntegrityCheck*> out;
  for (const auto& c : checks_) {
    if (!c.passed()) out.push_back(&c);
  }
  return out;
}

const IntegrityCheck* Integrity::find(std::string_view name) const {
  for (const auto& c : checks_) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json integrity_json(const Integrity& integrity) {
  nlohmann::json checks = nlohmann::json::array();
  nlohmann::json failed = nlohmann::json::array();
  for (const auto& c : integrity.checks()) {
    checks.push_back({{"name", c.name},
                      {"value", finite_or_null(c.value)},  // null: could not be computed (and failed)
                      {"limit", finite_or_null(c.limit)},
                      {"bound", c.bound == CheckBound::at_most ? "at_most" : "at_least"},
                      {"unit", c.unit},
                      {"basis", c.basis},
                      {"passed", c.passed()}});
    if (!c.passed()) failed.push_back(c.name);
  }
  return {{"verdict", integrity.good() ? "good" : "failed"}, {"checks", std::move(checks)}, {"failed", std::move(failed)}};
}

std::string failure_summary(const Integrity& integrity) {
  std::string out;
  for (const auto* c : integrity.failures()) {
    if (!out.empty()) out += "; ";
    out += fmt::format("{} {:.4g}{} {} {:.4g}{}", c->name, c->value, c->unit.empty() ? "" : " " + c->unit,
                       c->bound == CheckBound::at_most ? ">" : "<", c->limit, c->unit.empty() ? "" : " " + c->unit);
  }
  return out;
}

double chi_square_upper_quantile(double alpha, double dof) {
  if (!(dof > 0.0) || !(alpha > 0.0 && alpha < 1.0)) {
    throw std::invalid_argument(fmt::format("chi-square quantile needs dof > 0 and 0 < alpha < 1 (dof {}, alpha {})", dof, alpha));
  }
  const boost::math::chi_squared distribution(dof);
  return boost::math::quantile(boost::math::complement(distribution, alpha));
}

double sigma0_ratio_limit(double alpha, double redundancy) {
  return std::sqrt(chi_square_upper_quantile(alpha, redundancy) / redundancy);
}

}  // namespace tachy::core
