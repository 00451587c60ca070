// The training library's anchor translation unit (each concept folder adds its own sources).
namespace s2c::training {
const char* library_name() { return "s2c_training"; }
}  // namespace s2c::training
