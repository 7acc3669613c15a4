#pragma once
// The schema after the paper's Fig. 5, in three groups (dies; devices and parts of the cell;
// data made by simulation), and its ordered migrations. PRAGMA user_version is the version.

#include <string>
#include <vector>

namespace props::db {

// migrations()[k] takes a database from version k to k + 1.
const std::vector<std::string>& migrations();
inline int schemaVersion() {
  return static_cast<int>(migrations().size());
}

// The tables `props db FILE export-csv` may export, each with the column that ties it to a task.
struct ExportableTable {
  const char* name;
  const char* task_filter;  // SQL condition on ?1 = task id
};
const std::vector<ExportableTable>& exportableTables();

}  // namespace props::db
