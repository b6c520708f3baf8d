// SPDX-License-Identifier: Apache-2.0
// OpenMesh's global log streams (omerr, omlog, omout) kept off the console
// and out of data races.
//
// OpenMesh writes to process-wide streams whose target list is a plain
// std::vector: connecting a target while another thread writes crashed the
// region stage (issue 13 item 3). So: the streams are rerouted exactly once
// (route_openmesh_log, a thread-safe static initialisation that every writer
// path below runs first), their text is discarded unless a CaptureOpenMeshLog
// is alive, and every call into OpenMesh that may log holds
// openmesh_log_mutex() (the file reader; add_face_quietly's rare relinking
// case). add_face_quietly refuses the faces OpenMesh would refuse without
// calling it, so building meshes in parallel logs nothing.
#pragma once

#include <mutex>
#include <string>

#include "mesh/triangle_mesh.h"

namespace meshsimp {

// Held by any code that calls OpenMesh functions which may write to its log.
std::mutex& openmesh_log_mutex();

// Reroutes omerr/omlog/omout to our discarding buffer (once per process;
// later calls return at once). Safe to call from any thread.
void route_openmesh_log();

// Keeps OpenMesh's log text while alive (otherwise it is discarded). Hold
// openmesh_log_mutex() for its whole life.
class CaptureOpenMeshLog {
 public:
  CaptureOpenMeshLog();
  ~CaptureOpenMeshLog();
  CaptureOpenMeshLog(const CaptureOpenMeshLog&) = delete;
  CaptureOpenMeshLog& operator=(const CaptureOpenMeshLog&) = delete;
  std::string text();

 private:
  std::string captured_;
};

// TriMesh::add_face(a, b, c) without OpenMesh's log: a face OpenMesh would
// refuse with "complex vertex" or "complex edge" is refused here (invalid
// handle) before OpenMesh sees it, with OpenMesh's own predicates; the one
// case that needs OpenMesh to try (two existing edges whose patch must be
// relinked) runs under openmesh_log_mutex(). The mesh ends as add_face would
// leave it.
OpenMesh::FaceHandle add_face_quietly(TriMesh& mesh, OpenMesh::VertexHandle a, OpenMesh::VertexHandle b,
                                      OpenMesh::VertexHandle c);

}  // namespace meshsimp
