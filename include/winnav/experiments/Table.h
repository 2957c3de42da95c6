#pragma once
/// The text tables winnav prints and the README quotes: one home for their layout, so a table
/// reads the same on the terminal, in results.md and in the README.
#include <string>
#include <vector>

namespace winnav::experiments {

/// A header and rows of cells (every row as long as the header).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// Plain text: the first column left-aligned, the others right-aligned, two spaces between
  /// columns, a rule of dashes under the header; every line ends in '\n'.
  std::string text() const;
  /// A Markdown table: the first column left-aligned, the others right-aligned ("---:").
  std::string markdown() const;
};

/// `value` with `digits` decimals (printf's %.*f).
std::string fixed(double value, int digits = 2);

}  // namespace winnav::experiments
