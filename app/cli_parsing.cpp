#include "cli_parsing.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace maif::app {

Eigen::VectorXd parse_vector(const std::string& flag, const std::string& text, int expected) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const char* begin = item.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    while (end && *end == ' ') ++end;
    if (end == begin || (end && *end != '\0') || errno == ERANGE)
      throw std::invalid_argument(flag + ": '" + item + "' is not a number");
    if (!std::isfinite(v)) throw std::invalid_argument(flag + ": value " + std::to_string(values.size() + 1) +
                                                       " is not finite");
    values.push_back(v);
  }
  if (!text.empty() && text.back() == ',') throw std::invalid_argument(flag + ": trailing comma in '" + text + "'");
  if (values.empty()) throw std::invalid_argument(flag + ": no values given");
  if (expected >= 0 && static_cast<int>(values.size()) != expected)
    throw std::invalid_argument(flag + ": expected " + std::to_string(expected) + " comma-separated values, got " +
                                std::to_string(values.size()));
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

Eigen::VectorXd parse_per_joint(const std::string& flag, const std::string& text, int dof, double lower_bound) {
  Eigen::VectorXd v = parse_vector(flag, text, -1);
  if (v.size() == 1) v = Eigen::VectorXd::Constant(dof, v(0));
  if (v.size() != dof)
    throw std::invalid_argument(flag + ": expected 1 or " + std::to_string(dof) + " values, got " +
                                std::to_string(v.size()));
  for (int i = 0; i < dof; ++i)
    if (v(i) < lower_bound)
      throw std::invalid_argument(flag + ": value " + std::to_string(i + 1) + " must be >= " +
                                  std::to_string(lower_bound));
  return v;
}

bool parse_on_off(const std::string& flag, const std::string& text) {
  if (text == "on") return true;
  if (text == "off") return false;
  throw std::invalid_argument(flag + ": expected 'on' or 'off', got '" + text + "'");
}

const char* on_off_text(bool on) { return on ? "on" : "off"; }

}  // namespace maif::app
