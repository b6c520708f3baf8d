// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/ply_decoder.h"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>

#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"
#include "mesh/io/scan.h"

namespace meshsimp::ply {

using io::host_is_little_endian;
using io::read_raw;

bool scalar_type(const std::string& name, int* size, bool* is_float, bool* is_signed) {
  static const struct {
    const char* name;
    int size;
    bool fl;
    bool sg;
  } types[] = {
      {"char", 1, false, true},  {"int8", 1, false, true},   {"uchar", 1, false, false},  {"uint8", 1, false, false},
      {"short", 2, false, true}, {"int16", 2, false, true},  {"ushort", 2, false, false}, {"uint16", 2, false, false},
      {"int", 4, false, true},   {"int32", 4, false, true},  {"uint", 4, false, false},   {"uint32", 4, false, false},
      {"float", 4, true, true},  {"float32", 4, true, true}, {"double", 8, true, true},   {"float64", 8, true, true}};
  for (const auto& ty : types)
    if (name == ty.name) {
      *size = ty.size;
      *is_float = ty.fl;
      *is_signed = ty.sg;
      return true;
    }
  return false;
}

bool parse_encoding(const std::string& name, Encoding* encoding) {
  if (name == "ascii")
    *encoding = Encoding::kAscii;
  else if (name == "binary_little_endian")
    *encoding = Encoding::kBinaryLE;
  else if (name == "binary_big_endian")
    *encoding = Encoding::kBinaryBE;
  else
    return false;
  return true;
}

bool needs_swap(Encoding encoding) {
  return encoding != Encoding::kAscii && (encoding == Encoding::kBinaryLE) != host_is_little_endian();
}

double decode_scalar(const char* p, int size, bool is_float, bool is_signed, bool swap) {
  if (is_float) return size == 4 ? static_cast<double>(read_raw<float>(p, swap)) : read_raw<double>(p, swap);
  switch (size) {
    case 1:
      return is_signed ? static_cast<double>(static_cast<signed char>(*p))
                       : static_cast<double>(static_cast<unsigned char>(*p));
    case 2:
      return is_signed ? static_cast<double>(read_raw<std::int16_t>(p, swap))
                       : static_cast<double>(read_raw<std::uint16_t>(p, swap));
    case 4:
      return is_signed ? static_cast<double>(read_raw<std::int32_t>(p, swap))
                       : static_cast<double>(read_raw<std::uint32_t>(p, swap));
    default:
      return is_signed ? static_cast<double>(read_raw<std::int64_t>(p, swap))
                       : static_cast<double>(read_raw<std::uint64_t>(p, swap));
  }
}

// ------------------------------------------------------------------ input

namespace {

constexpr std::size_t kWindow = 1 << 20;  // the most a header line or an ASCII value may take

}  // namespace

struct Input::State {
  std::string path;
  std::FILE* file = nullptr;
  bool gz = false;
  z_stream zs{};
  bool zs_open = false, zs_end = false;
  std::vector<unsigned char> packed = std::vector<unsigned char>(1 << 16);
  std::uint64_t packed_total = 0;  // compressed bytes read
  std::uint64_t file_size = 0;     // on disk
  std::vector<char> buf = std::vector<char>(kWindow);
  std::size_t pos = 0, end = 0;
  std::uint64_t before = 0;  // bytes of the (inflated) file before buf[0]
  bool eof = false;

  ~State() {
    if (zs_open) inflateEnd(&zs);
    if (file) std::fclose(file);
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path + ": " + what); }

  std::size_t read_raw_bytes(void* to, std::size_t n) {
    const std::size_t got = std::fread(to, 1, n, file);
    if (got < n && std::ferror(file)) fail(std::string("cannot read: ") + std::strerror(errno));
    return got;
  }
  // Inflates into buf[end..]; returns the bytes added (0 at the end).
  std::size_t inflate_some() {
    if (zs_end) return 0;
    zs.next_out = reinterpret_cast<Bytef*>(buf.data() + end);
    zs.avail_out = static_cast<uInt>(buf.size() - end);
    for (;;) {
      if (zs.avail_in == 0) {
        const std::size_t got = read_raw_bytes(packed.data(), packed.size());
        packed_total += got;
        zs.next_in = packed.data();
        zs.avail_in = static_cast<uInt>(got);
        if (got == 0) fail("gzip data is truncated");
      }
      const int rc = inflate(&zs, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) {
        // Concatenated members (gzip -c a >> b): go on if more follows.
        if (zs.avail_in == 0) {
          unsigned char c;
          if (read_raw_bytes(&c, 1) == 0) {
            zs_end = true;
            break;
          }
          packed[0] = c;
          zs.next_in = packed.data();
          zs.avail_in = 1;
          ++packed_total;
        }
        inflateReset(&zs);
      } else if (rc == Z_MEM_ERROR) {
        throw std::bad_alloc();
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        fail(std::string("corrupt gzip data") + (zs.msg ? std::string(": ") + zs.msg : ""));
      }
      if (zs.avail_out == 0 || reinterpret_cast<char*>(zs.next_out) != buf.data() + end) break;
    }
    const std::size_t added = reinterpret_cast<char*>(zs.next_out) - (buf.data() + end);
    const std::uint64_t inflated = before + end + added;
    if (inflated > io::kBombFloor && inflated > io::kMaxInflateRatio * packed_total)
      fail(io::bomb_message(packed_total));
    return added;
  }
  // Keeps buf[pos..end) (moved to the front) and appends what follows in the
  // file; false when nothing could be added (end of file, or the window is
  // full: the caller's item is longer than kWindow).
  bool more() {
    if (eof) return false;
    if (pos > 0) {
      std::memmove(buf.data(), buf.data() + pos, end - pos);
      before += pos;
      end -= pos;
      pos = 0;
    }
    if (end == buf.size()) return false;
    const std::size_t added = gz ? inflate_some() : read_raw_bytes(buf.data() + end, buf.size() - end);
    if (added == 0) eof = true;
    end += added;
    return added > 0;
  }
  std::uint64_t offset() const { return before + pos; }
};

Input::Input(const std::string& path) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.path = path;
  s.file_size = io::regular_file_size(path);
  s.file = std::fopen(path.c_str(), "rb");
  if (!s.file) s.fail(std::string("cannot open: ") + std::strerror(errno));
  if (s.file_size == 0) s.fail("empty file");
  io::Format format;
  std::string shown;
  io::parse_format(path, true, &format, &shown);
  s.gz = format.gz;
  if (s.gz) {
    unsigned char magic[2] = {0, 0};
    if (s.read_raw_bytes(magic, 2) < 2 || magic[0] != 0x1f || magic[1] != 0x8b)
      s.fail("not a gzip file (the name ends in .gz)");
    s.packed[0] = magic[0], s.packed[1] = magic[1];
    s.zs.next_in = s.packed.data();
    s.zs.avail_in = 2;
    s.packed_total = 2;
    if (inflateInit2(&s.zs, 15 + 32) != Z_OK) s.fail("cannot initialise zlib");
    s.zs_open = true;
  }
}
Input::~Input() = default;


// ----------------------------------------------------------------- header

namespace {

using io::is_space;

// The next line (without its end: LF, CR LF, or a lone CR of old Mac
// files); false at the end of the file.
bool next_line(Input::State& in, std::string* line, bool* too_long) {
  *too_long = false;
  for (;;) {
    const char* start = in.buf.data() + in.pos;
    const std::size_t left = in.end - in.pos;
    std::size_t len = 0;
    while (len < left && start[len] != '\n' && start[len] != '\r') ++len;
    // A CR at the window's end may be the first half of CR LF: look further.
    if (len < left && !(start[len] == '\r' && len + 1 == left && !in.eof)) {
      line->assign(start, len);
      std::size_t skip = 1;
      if (start[len] == '\r' && len + 1 < left && start[len + 1] == '\n') skip = 2;
      in.pos += len + skip;
      return true;
    }
    if (!in.more()) {
      if (in.end - in.pos == in.buf.size()) {
        *too_long = true;
        return false;
      }
      if (in.pos < in.end && in.buf[in.end - 1] == '\r') continue;  // the CR ends the file's last line
      line->assign(in.buf.data() + in.pos, in.end - in.pos);
      in.pos = in.end;
      return !line->empty();
    }
  }
}

const char* element_plural(const std::string& name) {
  return name == "vertex" ? "vertices" : name == "face" ? "faces" : name == "tristrips" ? "strips" : nullptr;
}

}  // namespace

Header read_header(const std::string& path, Input& input) {
  Input::State& in = input.state();
  auto fail = [&](const std::string& what) -> InputError { return InputError(path + ": " + what); };
  while (in.end - in.pos < 4 && in.more()) {
  }
  const char* b = in.buf.data() + in.pos;
  if (in.end - in.pos < 4 || std::memcmp(b, "ply", 3) != 0 || (b[3] != '\n' && b[3] != '\r'))
    throw fail("not a PLY file (it does not start with 'ply')");
  Header h;
  bool have_format = false, have_end = false;
  std::string line;
  bool too_long = false;
  while (next_line(in, &line, &too_long)) {
    const std::vector<std::string> w = io::split_words(line);
    if (w.empty() || w[0] == "ply" || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      have_end = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() < 2) throw fail("PLY header has an empty 'format' line");
      if (!parse_encoding(w[1], &h.format)) throw fail("PLY header names unknown format '" + w[1] + "'");
      have_format = true;
    } else if (w[0] == "element") {
      Element e;
      if (w.size() < 3 || !io::token_to_u64(w[2], &e.count))
        throw fail("PLY header line '" + line + "' has no valid element count");
      e.name = w[1];
      for (const Element& other : h.elements)
        if (other.name == e.name) throw fail("PLY header declares the element '" + e.name + "' twice");
      h.elements.push_back(e);
    } else if (w[0] == "property") {
      if (h.elements.empty()) throw fail("PLY header has a property before any element");
      Property p;
      if (w.size() >= 5 && w[1] == "list") {
        bool count_float = false;
        p.is_list = true;
        if (!scalar_type(w[2], &p.count_size, &count_float, &p.count_signed) || count_float ||
            !scalar_type(w[3], &p.size, &p.is_float, &p.is_signed))
          throw fail("PLY header line '" + line + "' has an unknown or unusable type");
        p.name = w[4];
        p.type_name = w[3];
      } else if (w.size() >= 3 && w[1] != "list") {
        if (!scalar_type(w[1], &p.size, &p.is_float, &p.is_signed))
          throw fail("PLY header line '" + line + "' has unknown type '" + w[1] + "'");
        p.name = w[2];
        p.type_name = w[1];
      } else {
        throw fail("PLY header line '" + line + "' is malformed");
      }
      Element& e = h.elements.back();
      for (const Property& other : e.properties)
        if (other.name == p.name)
          throw fail("PLY header declares the property '" + p.name + "' twice in the element '" + e.name + "'");
      e.properties.push_back(p);
    } else {
      throw fail("PLY header has unknown line '" + io::shown_token(line) + "'");
    }
  }
  if (too_long) throw fail("PLY header has no 'end_header' line in its first " + std::to_string(kWindow) + " bytes");
  if (!have_end) throw fail("PLY header has no 'end_header' line (truncated or not a PLY file)");
  if (!have_format) throw fail("PLY header has no 'format' line");

  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    if (h.elements[i].name == "vertex") h.vertex = static_cast<int>(i);
    if (h.elements[i].name == "face") h.face = static_cast<int>(i);
    if (h.elements[i].name == "tristrips") h.strips = static_cast<int>(i);
  }
  if (h.vertex < 0) throw fail("PLY header declares no 'vertex' element");
  const Element& vertex = h.elements[h.vertex];
  for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
    const Property& p = vertex.properties[i];
    if (p.is_list) continue;
    if (p.name == "x") h.x = static_cast<int>(i);
    if (p.name == "y") h.y = static_cast<int>(i);
    if (p.name == "z") h.z = static_cast<int>(i);
  }
  if (h.x < 0 || h.y < 0 || h.z < 0) throw fail("PLY vertex element lacks x, y or z");
  h.positions_are_float = true;
  for (int i : {h.x, h.y, h.z}) h.positions_are_float = h.positions_are_float && vertex.properties[i].size == 4;
  // The faces: the list vertex_indices (or vertex_index) of `face` and of
  // `tristrips`; other elements (edges, materials, ...) are skipped.
  for (const auto& [element, list] : {std::pair<int, int*>{h.face, &h.face_list}, {h.strips, &h.strip_list}}) {
    if (element < 0) continue;
    const Element& e = h.elements[element];
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) *list = static_cast<int>(i);
    }
    if (*list < 0 && e.count > 0)
      throw fail("PLY " + e.name + " element has no 'vertex_indices' list property");
    if (*list >= 0 && e.properties[*list].is_float)
      throw fail("PLY " + e.name + " vertex indices are declared as '" + e.properties[*list].type_name +
                 "' (not an integer type)");
  }

  // Counts that cannot fit in the bytes after the header (known for an
  // uncompressed file; compressed, the records run out instead): binary
  // records hold at least their scalars and list counts, ASCII records at
  // least one character and one separator per value.
  if (!in.gz) {
    const std::uint64_t body = in.file_size - in.offset();
    std::uint64_t needed = 0;
    for (const Element& e : h.elements) {
      std::uint64_t record = 0;
      for (const Property& p : e.properties)
        record += h.format == Encoding::kAscii ? 2 : static_cast<std::uint64_t>(p.is_list ? p.count_size : p.size);
      if (record == 0) record = 1;  // an element without properties: nobody loops over it
      needed = io::saturating_add(needed, io::saturating_mul(record, e.count));
      if (needed > body + 1) {  // the last ASCII value needs no separator after it
        const char* plural = element_plural(e.name);
        throw fail("header declares " + std::to_string(e.count) + " " +
                   (plural ? std::string(plural) : "'" + e.name + "' elements") + " but the file has only " +
                   std::to_string(body) + " bytes after the header");
      }
    }
  }
  return h;
}

// ------------------------------------------------------------------- body

namespace {

struct BodyReader {
  const std::string& path;
  const Header& h;
  Input::State& in;
  bool swap;
  // ASCII: the last token read, in the window (valid until the window moves).
  const char* token = nullptr;
  std::size_t token_size = 0;

  InputError fail(const std::string& what) const { return InputError(path + ": " + what); }
  InputError truncated(const Element& e, std::uint64_t index) const {
    return fail("file is truncated: it ends inside " + e.name + " " + std::to_string(index) + " of " +
                std::to_string(e.count) + " declared in the header");
  }
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
  // ASCII: the next whitespace-separated token (false at the end of the file).
  bool next_token() {
    for (;;) {
      while (in.pos < in.end && space(in.buf[in.pos])) ++in.pos;
      if (in.pos < in.end) break;
      if (!in.more()) return false;
    }
    std::size_t e = in.pos;
    for (;;) {
      while (e < in.end && !space(in.buf[e])) ++e;
      if (e < in.end) break;
      const std::size_t offset = e - in.pos;
      const bool added = in.more();
      e = in.pos + offset;  // more() moves the window
      if (!added) {
        if (in.end - in.pos == in.buf.size()) throw fail("a value longer than " + std::to_string(kWindow) + " bytes");
        break;
      }
    }
    token = in.buf.data() + in.pos;
    token_size = e - in.pos;
    in.pos = e;
    return true;
  }
  // Makes n bytes available at in.pos (n <= kWindow).
  bool need(std::size_t n) {
    while (in.end - in.pos < n)
      if (!in.more()) return false;
    return true;
  }
  double binary(int size, bool fl, bool sg, const Element& e, std::uint64_t r) {
    if (in.end - in.pos < static_cast<std::size_t>(size) && !need(static_cast<std::size_t>(size))) throw truncated(e, r);
    const double v = decode_scalar(in.buf.data() + in.pos, size, fl, sg, swap);
    in.pos += static_cast<std::size_t>(size);
    return v;
  }
  // A binary integer (list counts and indices: never float).
  std::int64_t integer(int size, bool sg, const Element& e, std::uint64_t r) {
    if (in.end - in.pos < static_cast<std::size_t>(size) && !need(static_cast<std::size_t>(size))) throw truncated(e, r);
    const char* p = in.buf.data() + in.pos;
    in.pos += static_cast<std::size_t>(size);
    switch (size) {
      case 1:
        return sg ? static_cast<std::int64_t>(static_cast<signed char>(*p))
                  : static_cast<std::int64_t>(static_cast<unsigned char>(*p));
      case 2:
        return sg ? static_cast<std::int64_t>(read_raw<std::int16_t>(p, swap)) : read_raw<std::uint16_t>(p, swap);
      case 4:
        return sg ? static_cast<std::int64_t>(read_raw<std::int32_t>(p, swap)) : read_raw<std::uint32_t>(p, swap);
      default:
        return static_cast<std::int64_t>(decode_scalar(p, size, false, sg, swap));
    }
  }
  // Skips n bytes (any number: a list may be longer than the window).
  void skip(std::uint64_t n, const Element& e, std::uint64_t r) {
    while (n > 0) {
      if (in.pos == in.end && !in.more()) throw truncated(e, r);
      const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(n, in.end - in.pos));
      in.pos += take;
      n -= take;
    }
  }
  // A scalar value; for ASCII `token` keeps its text.
  double value(const Property& p, bool list_count, const Element& e, std::uint64_t r) {
    if (h.format != Encoding::kAscii)
      return list_count ? binary(p.count_size, false, p.count_signed, e, r) : binary(p.size, p.is_float, p.is_signed, e, r);
    if (!next_token()) throw truncated(e, r);
    double v = 0;
    if (!io::chars_to_double(token, token_size, &v))
      throw fail(e.name + " " + std::to_string(r) + ": '" + io::shown_token(std::string(token, token_size)) +
                 "' is not a number");
    return v;
  }
  std::string shown(double v) const {
    if (h.format == Encoding::kAscii) return io::shown_token(std::string(token, token_size));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  // Bytes left in an uncompressed file after the cursor (compressed: unknown).
  std::uint64_t bytes_left() const {
    return in.gz ? std::numeric_limits<std::uint64_t>::max() : in.file_size - std::min(in.file_size, in.offset());
  }
};

}  // namespace

int face_texcoord_list(const Header& h) {
  if (h.face < 0) return -1;
  const std::vector<Property>& properties = h.elements[h.face].properties;
  for (std::size_t k = 0; k < properties.size(); ++k)
    if (properties[k].is_list && properties[k].name == "texcoord" && static_cast<int>(k) != h.face_list)
      return static_cast<int>(k);
  return -1;
}

BodyEnd read_body(const std::string& path, const Header& h, Input& input, const VertexFn& on_vertex,
                  const FaceFn& on_face, const ValuesFn& on_values, const FaceValuesFn& on_face_texcoord) {
  BodyReader b{path, h, input.state(), needs_swap(h.format)};
  Input::State& in = input.state();
  const bool binary = h.format != Encoding::kAscii;
  const std::uint64_t nv = h.elements[h.vertex].count;
  int last = std::max(h.vertex, std::max(h.face, h.strips));
  std::vector<std::uint32_t> corners, strip, triangle(3);
  std::uint64_t strip_triangles = 0;
  std::vector<double> values, texcoord;
  const int texcoord_list = on_face_texcoord ? face_texcoord_list(h) : -1;
  std::vector<std::size_t> offset;  // binary records without lists: each property's byte offset
  for (int ei = 0; ei <= last; ++ei) {
    const Element& e = h.elements[ei];
    const bool is_vertex = ei == h.vertex, is_face = ei == h.face, is_strip = ei == h.strips;
    const int list = is_face ? h.face_list : is_strip ? h.strip_list : -1;
    // Records without properties hold no bytes: nothing to read (a
    // compressed file's count of them is unchecked; looping would hang).
    if (e.properties.empty()) continue;
    const bool want_values = is_vertex && on_values;
    if (want_values) values.assign(e.properties.size(), 0.0);
    // Binary records of scalars only have one size: taken whole from the
    // window (the fast path; the checks and messages are the general one's).
    std::size_t record = 0;
    offset.clear();
    for (const Property& prop : e.properties) {
      offset.push_back(record);
      record = prop.is_list ? 0 : record + static_cast<std::size_t>(prop.size);
      if (prop.is_list) break;
    }
    const bool fixed = binary && offset.size() == e.properties.size() && !e.properties.back().is_list &&
                       record > 0 && record <= kWindow / 2;
    if (fixed && !is_vertex) {  // skipped whole, as many records at a time as the window holds
      for (std::uint64_t r = 0; r < e.count;) {
        std::uint64_t take = std::min<std::uint64_t>(e.count - r, (in.end - in.pos) / record);
        if (take == 0) {
          if (!b.need(record)) throw b.truncated(e, r);
          continue;
        }
        in.pos += static_cast<std::size_t>(take * record);
        r += take;
      }
      continue;
    }
    for (std::uint64_t r = 0; r < e.count; ++r) {
      Vec3 p(0, 0, 0);
      if (fixed) {
        if (in.end - in.pos < record && !b.need(record)) throw b.truncated(e, r);
        const char* at = in.buf.data() + in.pos;
        in.pos += record;
        for (int c = 0; c < 3; ++c) {
          const Property& prop = e.properties[c == 0 ? h.x : c == 1 ? h.y : h.z];
          const char* q = at + offset[c == 0 ? h.x : c == 1 ? h.y : h.z];
          p[c] = prop.is_float && prop.size == 4 ? static_cast<double>(read_raw<float>(q, b.swap))
                                                 : decode_scalar(q, prop.size, prop.is_float, prop.is_signed, b.swap);
        }
        if (want_values)
          for (std::size_t k = 0; k < e.properties.size(); ++k) {
            const Property& prop = e.properties[k];
            values[k] = decode_scalar(at + offset[k], prop.size, prop.is_float, prop.is_signed, b.swap);
          }
      } else {
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          const Property& prop = e.properties[k];
          if (!prop.is_list) {
            if (binary && !is_vertex) {
              b.skip(static_cast<std::uint64_t>(prop.size), e, r);
              continue;
            }
            const double v = b.value(prop, false, e, r);
            if (is_vertex) {
              if (want_values) values[k] = v;
              if (static_cast<int>(k) == h.x) p[0] = v;
              if (static_cast<int>(k) == h.y) p[1] = v;
              if (static_cast<int>(k) == h.z) p[2] = v;
            }
            continue;
          }
          const bool keep = static_cast<int>(k) == list;
          const bool keep_texcoord = is_face && static_cast<int>(k) == texcoord_list;
          // Each item takes at least one byte (ASCII: and a separator).
          const std::uint64_t item_bytes = binary ? static_cast<std::uint64_t>(prop.size) : 1;
          std::uint64_t count = 0;
          if (binary) {
            const std::int64_t n = b.integer(prop.count_size, prop.count_signed, e, r);
            if (n < 0) throw b.fail(e.name + " " + std::to_string(r) + ": negative list length");
            if (static_cast<std::uint64_t>(n) * item_bytes > b.bytes_left()) throw b.truncated(e, r);
            count = static_cast<std::uint64_t>(n);
            if (!keep && !keep_texcoord) {
              b.skip(count * item_bytes, e, r);
              continue;
            }
          } else {
            const double n = b.value(prop, true, e, r);
            if (n < 0) throw b.fail(e.name + " " + std::to_string(r) + ": negative list length");
            if (n != std::floor(n))
              throw b.fail(e.name + " " + std::to_string(r) + ": bad list length '" + b.shown(n) + "'");
            if (n * static_cast<double>(item_bytes) > static_cast<double>(b.bytes_left())) throw b.truncated(e, r);
            count = static_cast<std::uint64_t>(n);
          }
          if (keep_texcoord) {
            texcoord.clear();
            for (std::uint64_t j = 0; j < count; ++j) texcoord.push_back(b.value(prop, false, e, r));
            continue;
          }
          if (keep) corners.clear();
          for (std::uint64_t j = 0; j < count; ++j) {
            double index = 0;
            if (binary) {
              index = static_cast<double>(b.integer(prop.size, prop.is_signed, e, r));
            } else {
              index = b.value(prop, false, e, r);
              if (!keep) continue;
              if (index != std::floor(index))
                throw b.fail((is_face ? "face " : "strip ") + std::to_string(r) + " (counting from 0): vertex index '" +
                             b.shown(index) + "' is not an integer");
            }
            if (is_strip && index == -1) {
              corners.push_back(std::numeric_limits<std::uint32_t>::max());  // restart
              continue;
            }
            if (index < 0)
              throw b.fail((is_face ? "face " : "strip ") + std::to_string(r) +
                           " (counting from 0) has a negative vertex index " + b.shown(index));
            if (index >= static_cast<double>(nv))
              throw b.fail((is_face ? "face " : "strip ") + std::to_string(r) + " (counting from 0) refers to vertex " +
                           b.shown(index) + " but the file has only " + std::to_string(nv) + " vertices");
            if (corners.size() >= (1u << 24))
              throw b.fail(e.name + " " + std::to_string(r) + " has more than 16777216 corners");
            corners.push_back(static_cast<std::uint32_t>(index));
          }
        }
      }
      if (is_vertex) {
        for (int c = 0; c < 3; ++c) {
          const Property& prop = e.properties[c == 0 ? h.x : c == 1 ? h.y : h.z];
          // Declared float: round what the text says the way every PLY reader does.
          if (prop.size == 4 && prop.is_float) p[c] = static_cast<double>(static_cast<float>(p[c]));
        }
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) io::throw_non_finite(path, r, p);
        if (std::abs(p[0]) > io::kMaxCoordinate || std::abs(p[1]) > io::kMaxCoordinate ||
            std::abs(p[2]) > io::kMaxCoordinate)
          io::check_coordinate_range(path, r, p);
        if (want_values) on_values(r, values);
        on_vertex(r, p);
      } else if (is_face) {
        if (texcoord_list >= 0) on_face_texcoord(r, texcoord);
        on_face(r, corners.data(), list >= 0 ? corners.size() : 0);
      } else if (is_strip && list >= 0) {
        // Triangle k of a run (from its third index on) is (s[k-2], s[k-1],
        // s[k]) with every other one reversed, so all wind alike; -1 starts
        // a new run; triangles with a repeated index only turn the strip.
        std::size_t run = 0;
        for (std::size_t k = 0; k < corners.size(); ++k) {
          if (corners[k] == std::numeric_limits<std::uint32_t>::max()) {
            run = 0;
            continue;
          }
          if (++run < 3) continue;
          const std::uint32_t a = corners[k - 2], c = corners[k - 1], d = corners[k];
          if (a == c || c == d || a == d) continue;
          if (run % 2 == 1)
            triangle = {a, c, d};
          else
            triangle = {c, a, d};
          ++strip_triangles;
          on_face(r, triangle.data(), 3);
        }
      }
    }
  }
  BodyEnd end;
  end.strip_triangles = strip_triangles;
  if (last + 1 == static_cast<int>(h.elements.size())) {
    // What follows the declared records: white space is harmless, anything
    // else is records the header does not count (or garbage).
    bool content = false;
    do {
      while (!content && in.pos < in.end && BodyReader::space(in.buf[in.pos])) ++in.pos;
      if (in.pos < in.end) content = true;
      end.trailing_bytes += in.end - in.pos;
      in.pos = in.end;
    } while (in.more());
  }
  return end;
}

}  // namespace meshsimp::ply
