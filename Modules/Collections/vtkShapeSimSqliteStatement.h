// RAII for one prepared SQLite statement, shared by the index's classes
// (vtkShapeSimShapeIndex, vtkShapeSimEmbeddingLists): a private header of the
// module, outside the wrapped and installed surface. A statement that does
// not prepare is null (operator bool false); the caller reports the
// database's error.
#ifndef vtkShapeSimSqliteStatement_h
#define vtkShapeSimSqliteStatement_h

#include <sqlite3.h>

class vtkShapeSimSqliteStatement
{
public:
  vtkShapeSimSqliteStatement(sqlite3* db, const char* sql)
  {
    if (sqlite3_prepare_v2(db, sql, -1, &this->Handle, nullptr) != SQLITE_OK)
    {
      this->Handle = nullptr;
    }
  }
  ~vtkShapeSimSqliteStatement() { sqlite3_finalize(this->Handle); }
  vtkShapeSimSqliteStatement(const vtkShapeSimSqliteStatement&) = delete;
  vtkShapeSimSqliteStatement& operator=(const vtkShapeSimSqliteStatement&) = delete;
  sqlite3_stmt* operator*() const { return this->Handle; }
  explicit operator bool() const { return this->Handle != nullptr; }

private:
  sqlite3_stmt* Handle = nullptr;
};

#endif
