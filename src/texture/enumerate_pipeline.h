// `texture enumerate` as one library call: the truss topologies of thesis §5.3 with the count
// after every filter, their interface families and printability, and the files topologies.json
// and, optionally, wires/NNNN.wire (every topology at default node positions, full cell).
#pragma once

#include <string>
#include <vector>

#include "core/output.h"
#include "core/progress.h"
#include "core/report.h"
#include "texture/enumerate.h"

namespace fabkit::texture {

struct EnumerateStats {
  std::int64_t candidates = 0;
  std::vector<StageCount> stages;  //!< the count after each filter
  int topologies = 0;
  int printable_at_default = 0;    //!< topologies that pass the support test at default offsets
  struct Family {
    int id = 0;
    std::string key;
    int size = 0;
  };
  std::vector<Family> families;
  double enumeration_seconds = 0;
  //! report.json stats: candidates, stages [{filter, count}], topologies, printable_at_default,
  //! families [{id, key, size}], enumeration_seconds.
  Json to_json() const;
};

struct EnumerateResult {
  Enumeration enumeration;
  EnumerateStats stats;
  std::vector<StageTime> stages;  //!< enumerate

  std::string summary() const;
};

EnumerateResult enumerate(const EnumerateOptions& options, const ProgressCallback& progress = {});

//! topologies.json, and with `wires` every topology as wires/NNNN.wire, into `dir`.
void write_enumerate_outputs(const EnumerateResult& result, bool wires, const OutputDir& dir,
                             const ProgressCallback& progress = {});

}  // namespace fabkit::texture
