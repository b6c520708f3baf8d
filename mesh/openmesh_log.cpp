// SPDX-License-Identifier: Apache-2.0
#include "mesh/openmesh_log.h"

#include <iostream>
#include <new>
#include <streambuf>

#include <OpenMesh/Core/System/omstream.hh>

namespace meshsimp {

std::mutex& openmesh_log_mutex() {
  static std::mutex m;
  return m;
}

namespace {

// Where omerr/omlog/omout write once rerouted: into the active capture, or
// nowhere. OpenMesh's multiplex_streambuf calls us under its own mutex;
// `capture` is set and cleared under openmesh_log_mutex().
class OpenMeshLogSink : public std::streambuf {
 public:
  std::string* capture = nullptr;

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return 0;
    const char ch = static_cast<char>(c);
    xsputn(&ch, 1);
    return c;
  }
  std::streamsize xsputn(const char* text, std::streamsize n) override {
    if (capture) capture->append(text, static_cast<std::size_t>(n));
    return n;
  }
};

// Built in static storage and never destroyed: OpenMesh may still log while
// statics are torn down at exit. Connected once: OpenMesh 9's disconnect
// drops its target without deleting it, and connecting while another thread
// logs races on the target vector.
OpenMeshLogSink& openmesh_log_sink() {
  static OpenMeshLogSink* sink = [] {
    struct Routed {
      OpenMeshLogSink sink;
      std::ostream stream{&sink};
    };
    alignas(Routed) static unsigned char storage[sizeof(Routed)];
    Routed* routed = new (storage) Routed;
    for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) {
      s->disconnect(std::cerr);
      s->disconnect(std::cout);
      s->disconnect(std::clog);
      s->connect(routed->stream);
    }
    return &routed->sink;
  }();
  return *sink;
}

void flush_openmesh_log() {
  for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) s->flush();
}

}  // namespace

void route_openmesh_log() { openmesh_log_sink(); }

CaptureOpenMeshLog::CaptureOpenMeshLog() {
  flush_openmesh_log();  // text written before us is not ours
  openmesh_log_sink().capture = &captured_;
}
CaptureOpenMeshLog::~CaptureOpenMeshLog() {
  flush_openmesh_log();
  openmesh_log_sink().capture = nullptr;
}
std::string CaptureOpenMeshLog::text() {
  flush_openmesh_log();
  return captured_;
}

OpenMesh::FaceHandle add_face_quietly(TriMesh& mesh, OpenMesh::VertexHandle a, OpenMesh::VertexHandle b,
                                      OpenMesh::VertexHandle c) {
  // PolyConnectivity::add_face's checks, in its order, before it changes
  // anything: each corner must be on a boundary (or isolated), each existing
  // edge must have a free side.
  const OpenMesh::VertexHandle v[3] = {a, b, c};
  OpenMesh::HalfedgeHandle edge[3];
  for (int i = 0; i < 3; ++i) {
    if (!mesh.is_boundary(v[i])) return OpenMesh::FaceHandle();  // "complex vertex"
    edge[i] = mesh.find_halfedge(v[i], v[(i + 1) % 3]);
    if (edge[i].is_valid() && !mesh.is_boundary(edge[i])) return OpenMesh::FaceHandle();  // "complex edge"
  }
  // Two consecutive existing edges that are not already consecutive make
  // OpenMesh relink a patch, which can fail ("patch re-linking failed") after
  // it has changed the mesh; only OpenMesh can say, so it tries, under the
  // log mutex.
  bool relink = false;
  for (int i = 0; i < 3; ++i) {
    const OpenMesh::HalfedgeHandle in = edge[i], out = edge[(i + 1) % 3];
    if (in.is_valid() && out.is_valid() && mesh.next_halfedge_handle(in) != out) relink = true;
  }
  if (!relink) return mesh.add_face(a, b, c);
  route_openmesh_log();
  std::lock_guard<std::mutex> lock(openmesh_log_mutex());
  return mesh.add_face(a, b, c);
}

}  // namespace meshsimp
