#pragma once

namespace satstereo {

// A base for the classes that own a resource (a file, a lock, a GDAL or PROJ handle, a scratch
// buffer): neither copied nor moved, as boost::noncopyable.
class NonCopyable {
 protected:
  NonCopyable() = default;
  ~NonCopyable() = default;

 public:
  NonCopyable(const NonCopyable&) = delete;
  NonCopyable& operator=(const NonCopyable&) = delete;
};

}  // namespace satstereo
