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

//! The answer to one statement: its column names and its rows, in the order SQLite gave them.
struct SqlAnswer {
  std::vector<std::string> columns;
  std::vector<std::vector<SqlValue>> rows;
  bool truncated = false;  //!< more rows followed than SqlBounds::max_rows: they were not read
};

//! What one statement may cost: a person's typo (a recursive CTE without an end, randomblob(1e9))
//! must not hold the shell, or its memory, for good.
struct SqlBounds {
  double seconds = 10;  //!< wall time; then the statement is stopped
  std::int64_t max_value_bytes = std::int64_t{16}
                                 << 20;  //!< a string or blob (SQLITE_LIMIT_LENGTH)
  std::size_t max_rows = 10000;          //!< rows kept; the answer says when more came
};

}  // namespace lost3dsg
