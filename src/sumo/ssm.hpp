#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace rampmerge::sumo {

// One conflict SUMO's SSM device logged for an equipped vehicle (its <conflict> element), the
// measures the project asks for (SsmOptions): SUMO writes "NA" for a measure it did not see
// cross its threshold, read here as +inf for TTC and PET and 0 for DRAC.
struct SsmConflict {
  std::string ego;  // the equipped vehicle
  std::string foe;
  double begin_s = 0.0;
  double end_s = 0.0;
  double min_ttc_s = std::numeric_limits<double>::infinity();
  double max_drac_mps2 = 0.0;
  double pet_s = std::numeric_limits<double>::infinity();

  bool operator==(const SsmConflict&) const = default;
};

// Reads an SSM output file as SUMO writes it (<SSMLog><conflict ...><minTTC value=.../>...).
// Throws: IoError naming the file and the line if it cannot be read, is not well-formed XML or a
// conflict's value is not a number.
std::vector<SsmConflict> read_ssm_output(const std::filesystem::path& file);

// The same from text; `source` names it in errors.
std::vector<SsmConflict> parse_ssm_output(const std::string& text, const std::string& source);

}  // namespace rampmerge::sumo
