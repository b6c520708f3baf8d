// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/openmesh_import.h"

#include <iostream>
#include <new>
#include <streambuf>

#include <OpenMesh/Core/System/omstream.hh>

namespace meshsimp::io {

std::mutex& openmesh_log_mutex() {
  static std::mutex m;
  return m;
}

namespace {

// OpenMesh's log streams (omerr, omlog, omout) are rerouted once per process
// to this buffer, which passes text on to where it went before (stderr,
// stdout) except while a CaptureOpenMeshLog is alive, when it keeps it.
// Connecting and disconnecting per read would leak: OpenMesh 9's
// multiplex_streambuf::disconnect drops its target without deleting it.
class OpenMeshLogRouter : public std::streambuf {
 public:
  explicit OpenMeshLogRouter(std::ostream* pass_to) : pass_to_(pass_to) {}
  std::string* capture = nullptr;  // set under openmesh_log_mutex()

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return 0;
    const char ch = static_cast<char>(c);
    xsputn(&ch, 1);
    return c;
  }
  std::streamsize xsputn(const char* text, std::streamsize n) override {
    if (capture)
      capture->append(text, static_cast<std::size_t>(n));
    else if (pass_to_)
      pass_to_->write(text, n);
    return n;
  }

 private:
  std::ostream* pass_to_;
};

std::vector<OpenMeshLogRouter*>& openmesh_log_routers() {
  static std::vector<OpenMeshLogRouter*> routers = [] {
    std::vector<OpenMeshLogRouter*> out;
    for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) {
      std::ostream* pass_to = nullptr;
      if (s->disconnect(std::cerr)) pass_to = &std::cerr;
      if (s->disconnect(std::cout)) pass_to = &std::cout;
      // Built in static storage and never destroyed: OpenMesh may still log
      // while statics are torn down at exit.
      struct Routed {
        OpenMeshLogRouter router;
        std::ostream stream;
        explicit Routed(std::ostream* p) : router(p), stream(&router) {}
      };
      alignas(Routed) static unsigned char storage[3][sizeof(Routed)];
      Routed* routed = new (storage[out.size()]) Routed(pass_to);
      s->connect(routed->stream);
      out.push_back(&routed->router);
    }
    return out;
  }();
  return routers;
}

}  // namespace

CaptureOpenMeshLog::CaptureOpenMeshLog() {
  for (OpenMeshLogRouter* r : openmesh_log_routers()) r->capture = &captured_;
}
CaptureOpenMeshLog::~CaptureOpenMeshLog() {
  for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) s->flush();
  for (OpenMeshLogRouter* r : openmesh_log_routers()) r->capture = nullptr;
}
std::string CaptureOpenMeshLog::text() {
  for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) s->flush();
  return captured_;
}

std::string first_line(const std::string& text) {
  std::size_t b = text.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  std::size_t e = text.find('\n', b);
  std::string line = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

}  // namespace meshsimp::io
