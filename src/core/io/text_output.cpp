#include "core/io/text_output.h"

#include <cstdio>

#include "core/error.h"
#include "core/output.h"

namespace fabkit {

void write_text_file(const std::string& path, const std::string& text) {
  OutputFile file(path);  // throws InputError("PATH: cannot write output (...)") for a bad folder
  std::FILE* f = std::fopen(file.temp_path().c_str(), "wb");
  const bool written = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = f && std::fclose(f) == 0;
  if (!written || !closed) throw InputError(path + ": cannot write");
  file.commit();
}

void write_obj_polylines(const std::string& path, const std::vector<std::vector<Vec3>>& polylines,
                         const std::string& header) {
  std::string text = "# " + header + "\n";
  int base = 1;
  for (const auto& line : polylines) {
    for (const Vec3& q : line) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "v %.6f %.6f %.6f\n", q.x(), q.y(), q.z());
      text += buf;
    }
    text += "l";
    for (size_t i = 0; i < line.size(); ++i) text += " " + std::to_string(base + static_cast<int>(i));
    text += "\n";
    base += static_cast<int>(line.size());
  }
  write_text_file(path, text);
}

}  // namespace fabkit
