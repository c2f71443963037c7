// Copyright (c) hitask contributors. BSD-3-Clause.
// Fuzz target: bytes -> one line of a QP recording -> parse_qp_record (apps/src/qp_replay.hpp).
// Properties: the reader returns a record or throws InvalidArgument (documented); any other
// exception or a crash is a finding. A record it returns is consistent: problem sized exactly
// (capacity == dims), non-negative sizes, the recorded x (if any) of size n, and the problem is
// a valid QP (find_defect reports nothing), since the replay hands it to backends as is.
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/qp_check.hpp"
#include "qp_replay.hpp"

namespace hitask::fuzz {

int qp_replay_one_input(const std::uint8_t* data, std::size_t size) {
  if (size > 65536)
    return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const app::QpRecord r = app::parse_qp_record(text, 7, "fuzz.jsonl");
    check(r.line == 7, "record line number not kept");
    const QpDims dims = r.problem.dims();
    check(dims.variables >= 0 && dims.rows >= 0, "negative problem size");
    check(r.problem.capacity() == dims, "problem not sized exactly");
    if (r.x)
      check(r.x->size() == dims.variables, "recorded x has the wrong size");
    const ProblemDefect defect = find_defect(r.problem);
    check(!defect, "the reader accepted an invalid QP: " + defect.describe(r.problem));
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    check(what.rfind("fuzz.jsonl:7:", 0) == 0, "error without source:line: " + what);
  } catch (const PropertyViolation&) {
    throw;
  } catch (const std::exception& e) {
    check(false, std::string("undocumented exception from the reader: ") + e.what());
  }
  return 0;
}

}  // namespace hitask::fuzz
