// The blackboard's schema as numbered SQL migrations, compiled into the program from
// schema/migrations/NNNN_name.sql. Migration N takes a database from version N-1 to N; the
// store applies the missing ones in order inside one transaction when it opens a database.
//
// Immutable data; safe to use from any thread.
#pragma once

#include <span>
#include <string_view>

namespace aex::schema {

struct Migration {
  int version;            // 1, 2, ...; contiguous
  std::string_view name;  // the file name without number and extension
  std::string_view sql;   // one or more statements
};

// All migrations, in version order.
std::span<const Migration> Migrations();

// The schema version this build writes: the last migration's version.
int LatestVersion();

}  // namespace aex::schema
