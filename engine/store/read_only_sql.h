// engine/store/read_only_sql.h: what Store::run_read_only_sql() answers: one SQL statement a
// person typed (the shell's .sql), its columns and rows as SQLite typed them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace lost3dsg {

//! A blob in an answer, by its size only: nothing shows a person its bytes.
struct BlobSize {
  std::size_t bytes = 0;
};

//! One cell: NULL, an integer, a real, a text or a blob.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string, BlobSize>;

//! The answer to one statement: its column names and every row, in the order SQLite gave them.
struct SqlAnswer {
  std::vector<std::string> columns;
  std::vector<std::vector<SqlValue>> rows;
};

}  // namespace lost3dsg
