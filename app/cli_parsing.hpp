#pragma once
// Parsing and validation helpers shared by the `maif` subcommands. Every failure throws
// std::invalid_argument with a one-line message that names the flag.
#include <Eigen/Core>
#include <string>

namespace maif::app {

// "a,b,c" -> vector; requires exactly `expected` finite values (expected < 0: any count >= 1).
Eigen::VectorXd parse_vector(const std::string& flag, const std::string& text, int expected);

// One value for every joint: "v" (broadcast) or "v1,...,vn"; all finite and >= lower_bound.
Eigen::VectorXd parse_per_joint(const std::string& flag, const std::string& text, int dof, double lower_bound);

bool parse_on_off(const std::string& flag, const std::string& text);
// The text parse_on_off reads back: "on" or "off" (flag defaults, messages).
const char* on_off_text(bool on);

}  // namespace maif::app
