#pragma once

#include <string>
#include <vector>

namespace rampmerge::report {

// A Markdown table: header row, separator, rows. Cells are written as given.
std::string markdown_table(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows);

}  // namespace rampmerge::report
