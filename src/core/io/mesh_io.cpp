// placeholder until the readers land (being written now)
#include "core/io/mesh_io.h"
#include "core/error.h"
namespace fabkit {
Mesh read_mesh(const std::string& path) { throw InternalError("read_mesh: not yet implemented"); }
void write_mesh(const Mesh&, const std::string&, const WriteOptions&) { throw InternalError("write_mesh: not yet implemented"); }
}
