// The byte-layout tables of docs/s7-data-blocks.md, read as the oracle of the
// block layout (tests/transport, tests/bilateral). RLC_DOCS_DIR is the docs folder.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rlc::test {

struct DocRow {
  std::size_t offset;
  std::string name, type, unit;
};

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t`");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t`");
  return s.substr(b, e - b + 1);
}

/// The rows of the table after `marker` (e.g. "<!-- rlc:command-block -->").
inline std::vector<DocRow> doc_table(const std::string& marker) {
  std::ifstream in(std::string(RLC_DOCS_DIR) + "/s7-data-blocks.md");
  EXPECT_TRUE(in.good()) << "cannot open docs/s7-data-blocks.md";
  std::string line;
  while (std::getline(in, line) && line.find(marker) == std::string::npos) {
  }
  std::vector<DocRow> rows;
  int row = 0;
  while (std::getline(in, line) && !line.empty() && line[0] == '|') {
    if (row++ < 2) continue;  // header and alignment rows
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    std::string cell;
    while (std::getline(ss, cell, '|')) cells.push_back(trim(cell));
    if (cells.size() < 4) {
      ADD_FAILURE() << "bad table row: " << line;
      continue;
    }
    const auto dot = cells[0].find('.');
    EXPECT_EQ(cells[0].substr(dot + 1), "0") << "byte-aligned offsets end in .0: " << line;
    rows.push_back({std::stoul(cells[0].substr(0, dot)), cells[1], cells[2], cells[3]});
  }
  return rows;
}

/// Byte offset of the row named `name` (ADD_FAILURE and 0 when missing).
inline std::size_t doc_offset(const std::vector<DocRow>& rows, const std::string& name) {
  for (const auto& r : rows)
    if (r.name == name) return r.offset;
  ADD_FAILURE() << "no row " << name << " in docs/s7-data-blocks.md";
  return 0;
}

}  // namespace rlc::test
