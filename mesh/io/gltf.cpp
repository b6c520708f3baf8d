// SPDX-License-Identifier: Apache-2.0
// glTF 2.0 output (.glb, or .gltf beside its .bin) through Debian's tinygltf:
// POSITION, NORMAL, COLOR_0, TEXCOORD_0 per vertex (a texture-cut mesh's
// copies stay separate vertices, as glTF needs), one primitive per material;
// materials from the OBJ's .mtl files (Kd, map_Kd) referencing the same
// image files, by a path relative to the output (images are never copied).
#include "mesh/io/gltf.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"

namespace meshsimp::io {

namespace {

struct MtlMaterial {
  double kd[3] = {1, 1, 1};
  std::string map_kd;  // as written in the .mtl, relative to it
  std::string directory;
};

// newmtl / Kd / map_Kd of the libraries; a library that cannot be read gives no materials.
std::map<std::string, MtlMaterial> read_libraries(const MeshAttributes& a) {
  std::map<std::string, MtlMaterial> out;
  for (const std::string& library : a.material_libraries) {
    const std::filesystem::path file = std::filesystem::path(a.source_directory) / library;
    std::ifstream in(file);
    std::string line, current;
    while (std::getline(in, line)) {
      std::istringstream words(line);
      std::string key;
      words >> key;
      if (key == "newmtl") {
        words >> current;
        out[current].directory = file.parent_path().string();
      } else if (key == "Kd" && !current.empty()) {
        for (double& c : out[current].kd) words >> c;
      } else if (key == "map_Kd" && !current.empty()) {
        std::string rest;
        std::getline(words, rest);
        const std::size_t b = rest.find_first_not_of(" \t\r");
        if (b != std::string::npos) out[current].map_kd = rest.substr(b, rest.find_last_not_of(" \t\r") + 1 - b);
      }
    }
  }
  return out;
}

template <class T>
std::size_t append(std::vector<unsigned char>& data, const std::vector<T>& values) {
  while (data.size() % 4) data.push_back(0);
  const std::size_t at = data.size();
  data.resize(at + values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(data.data() + at, values.data(), values.size() * sizeof(T));
  return at;
}

int add_view(tinygltf::Model& model, std::size_t offset, std::size_t length, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, std::size_t count, int type, int component) {
  tinygltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.count = count;
  accessor.type = type;
  accessor.componentType = component;
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size() - 1);
}

}  // namespace

void write_gltf(const std::string& path, const TriMesh& mesh, const LiveMesh& live, const MeshAttributes* a,
                bool binary) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "meshsimp";
  model.buffers.resize(1);
  std::vector<unsigned char>& data = model.buffers[0].data;
  const std::size_t n = live.vertices.size();

  std::vector<float> positions(3 * n);
  std::vector<double> lo(3, 0), hi(3, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(live.vertices[i]));
    for (int c = 0; c < 3; ++c) {
      positions[3 * i + c] = static_cast<float>(p[c]);
      const double f = positions[3 * i + c];
      lo[c] = i == 0 ? f : std::min(lo[c], f);
      hi[c] = i == 0 ? f : std::max(hi[c], f);
    }
  }
  tinygltf::Primitive prototype;
  prototype.mode = TINYGLTF_MODE_TRIANGLES;
  {
    const std::size_t at = append(data, positions);
    const int accessor = add_accessor(model, add_view(model, at, positions.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                      n, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
    model.accessors[accessor].minValues = lo;
    model.accessors[accessor].maxValues = hi;
    prototype.attributes["POSITION"] = accessor;
  }
  const auto channel = [&](std::initializer_list<AttributeRole> roles, const char* name, int type,
                           auto value) {
    if (!a) return;
    std::vector<int> index;
    for (const AttributeRole r : roles) {
      index.push_back(a->find(r));
      if (index.back() < 0) return;
    }
    std::vector<float> values;
    values.reserve(n * index.size());
    for (std::size_t i = 0; i < n; ++i) value(live.vertices[i], index, values);
    const std::size_t at = append(data, values);
    prototype.attributes[name] = add_accessor(model, add_view(model, at, values.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                              n, type, TINYGLTF_COMPONENT_TYPE_FLOAT);
  };
  using R = AttributeRole;
  channel({R::normal_x, R::normal_y, R::normal_z}, "NORMAL", TINYGLTF_TYPE_VEC3,
          [&](int v, const std::vector<int>& k, std::vector<float>& out) {
            Vec3 normal(a->vertex[k[0]].values[v], a->vertex[k[1]].values[v], a->vertex[k[2]].values[v]);
            const double len = normal.norm();
            normal = len > 0 ? normal / len : Vec3(0, 0, 1);  // glTF requires unit normals
            for (int c = 0; c < 3; ++c) out.push_back(static_cast<float>(normal[c]));
          });
  channel({R::red, R::green, R::blue}, "COLOR_0", TINYGLTF_TYPE_VEC3,
          [&](int v, const std::vector<int>& k, std::vector<float>& out) {
            for (int c = 0; c < 3; ++c)
              out.push_back(static_cast<float>(std::clamp(a->unit_color(k[c], v), 0.0, 1.0)));
          });
  // glTF's texture origin is the top left, OBJ's and PLY's the bottom left.
  channel({R::tex_u, R::tex_v}, "TEXCOORD_0", TINYGLTF_TYPE_VEC2,
          [&](int v, const std::vector<int>& k, std::vector<float>& out) {
            out.push_back(static_cast<float>(a->vertex[k[0]].values[v]));
            out.push_back(static_cast<float>(1.0 - a->vertex[k[1]].values[v]));
          });

  // Materials: the .mtl's Kd and map_Kd; one image per distinct file.
  const std::map<std::string, MtlMaterial> library = a ? read_libraries(*a) : std::map<std::string, MtlMaterial>();
  std::map<std::string, int> image_of;
  const std::filesystem::path out_dir = std::filesystem::absolute(path).parent_path();
  if (a)
    for (const std::string& name : a->materials) {
      tinygltf::Material material;
      material.name = name;
      material.doubleSided = true;
      const auto it = library.find(name);
      if (it != library.end()) {
        const MtlMaterial& m = it->second;
        material.pbrMetallicRoughness.baseColorFactor = {m.kd[0], m.kd[1], m.kd[2], 1.0};
        material.pbrMetallicRoughness.metallicFactor = 0;
        if (!m.map_kd.empty()) {
          const std::filesystem::path image = std::filesystem::absolute(std::filesystem::path(m.directory) / m.map_kd);
          const std::string uri = std::filesystem::relative(image, out_dir).generic_string();
          auto [slot, fresh] = image_of.try_emplace(uri, static_cast<int>(model.images.size()));
          if (fresh) {
            tinygltf::Image im;
            im.uri = uri;
            model.images.push_back(im);
            tinygltf::Texture texture;
            texture.source = slot->second;
            texture.sampler = 0;
            model.textures.push_back(texture);
          }
          material.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
          material.pbrMetallicRoughness.baseColorTexture.index = slot->second;
        }
      }
      model.materials.push_back(material);
    }
  if (!model.textures.empty()) {
    tinygltf::Sampler sampler;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
    model.samplers.push_back(sampler);
  }

  // One primitive per material, in material order.
  std::map<int, std::vector<std::uint32_t>> indices;
  for (const auto& t : live.faces) {
    const int m = a && !a->material.empty() ? a->material[live.vertices[t[0]]] : -1;
    for (int c = 0; c < 3; ++c) indices[m].push_back(static_cast<std::uint32_t>(t[c]));
  }
  tinygltf::Mesh gltf_mesh;
  for (const auto& [m, list] : indices) {
    const std::size_t at = append(data, list);
    tinygltf::Primitive primitive = prototype;
    primitive.indices = add_accessor(model, add_view(model, at, list.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                     list.size(), TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    primitive.material = m;
    gltf_mesh.primitives.push_back(primitive);
  }
  model.meshes.push_back(gltf_mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // .gltf: the buffer goes to NAME.bin beside it (written first, also
  // through a temporary file), the JSON names it.
  const std::string bin_name = std::filesystem::path(path).stem().string() + ".bin";
  if (!binary) {
    write_file_atomically(std::filesystem::path(path).replace_extension(".bin").string(), [&](const std::string& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
      out.close();
      if (!out) throw OutputError(path + ": cannot write its .bin");
    });
  }
  std::ostringstream text;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, text, !binary, binary)) throw OutputError(path + ": tinygltf could not write it");
  std::string bytes = text.str();
  if (!binary) {
    nlohmann::json json = nlohmann::json::parse(bytes);
    json["buffers"][0]["uri"] = bin_name;
    bytes = json.dump(2) + "\n";
  }
  write_file_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw OutputError(path + ": cannot write: " + std::strerror(errno));
  });
}

}  // namespace meshsimp::io
