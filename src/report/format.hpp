#pragma once

#include <string>
#include <vector>

namespace rampmerge::report {

// The shortest decimal text that reads back as exactly v ("25", "0.1", "-1.5e-07"), so output
// files are byte-identical whenever the numbers are.
std::string number(double v);

// A percentage with one decimal ("12.5"), or "-" when there are no episodes.
std::string percent(long long part, long long whole);

// A Markdown table: header row, separator, rows. Cells are written as given.
std::string markdown_table(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows);

}  // namespace rampmerge::report
