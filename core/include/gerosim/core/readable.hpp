#pragma once
// Keys made readable for people: one place for the unit symbols of key suffixes.
#include <string>
#include <utility>

namespace gerosim {

/// "delivery_flow_lpm" -> {"delivery flow", "L/min"}; "speed_rpm" -> {"speed", "rpm"}; a key
/// without a known unit suffix -> {its words, ""}. Units as people write them (µm, mm², cm³/rev).
std::pair<std::string, std::string> words_and_unit(const std::string& key);

/// "delivery flow [L/min]", or the words alone without a unit.
std::string readable_key(const std::string& key);

}  // namespace gerosim
