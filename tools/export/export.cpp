#include "export.h"

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "codec.h"
#include "sph.pb.h"
#include "topics.h"

namespace sph::exporter {

namespace {

std::string numbered(std::string_view stem, std::size_t n, std::string_view ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%06zu.", n);
  return std::string(stem) + buf + std::string(ext);
}

void write_file(const std::filesystem::path& path, const std::string& text, ExportSummary& sum) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  sum.bytes += text.size();
}

// --- VTK XML -------------------------------------------------------------------------------------
// Raw appended data: each array is a UInt64 byte count followed by its bytes, and each DataArray's
// offset counts from the first byte after the '_' that opens the appended section.
class AppendedArrays {
 public:
  std::size_t add(const void* data, std::size_t bytes) {
    const std::size_t offset = blob_.size();
    const std::uint64_t n = bytes;
    blob_.append(reinterpret_cast<const char*>(&n), sizeof n);
    blob_.append(static_cast<const char*>(data), bytes);
    return offset;
  }
  const std::string& blob() const { return blob_; }

 private:
  std::string blob_;
};

std::string data_array(std::string_view type, std::string_view name, int components,
                       std::size_t offset) {
  std::string s = "<DataArray type=\"" + std::string(type) + "\"";
  if (!name.empty()) s += " Name=\"" + std::string(name) + "\"";
  if (components > 1) s += " NumberOfComponents=\"" + std::to_string(components) + "\"";
  return s + " format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
}

std::string vtu(std::size_t points, std::size_t cells, const std::string& point_data,
                const std::string& points_xml, const std::string& cells_xml,
                const AppendedArrays& arrays) {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"" +
      std::to_string(points) + "\" NumberOfCells=\"" + std::to_string(cells) + "\">\n";
  s += point_data + "<Points>\n" + points_xml + "</Points>\n<Cells>\n" + cells_xml +
       "</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  s += arrays.blob();
  s += "\n</AppendedData>\n</VTKFile>\n";
  return s;
}

// Cells of one kind: connectivity, offsets and types as Int32 / UInt8 arrays.
std::string cell_arrays(AppendedArrays& arrays, const std::vector<std::int32_t>& connectivity,
                        std::size_t cells, int per_cell, std::uint8_t vtk_type) {
  std::vector<std::int32_t> offsets(cells);
  for (std::size_t i = 0; i < cells; ++i) offsets[i] = static_cast<std::int32_t>((i + 1) * per_cell);
  std::vector<std::uint8_t> types(cells, vtk_type);
  std::string s = data_array("Int32", "connectivity", 1,
                             arrays.add(connectivity.data(), connectivity.size() * 4));
  s += data_array("Int32", "offsets", 1, arrays.add(offsets.data(), offsets.size() * 4));
  s += data_array("UInt8", "types", 1, arrays.add(types.data(), types.size()));
  return s;
}

std::string particles_vtu(const v1::ParticleFrame& f) {
  const std::size_t n = f.particle_count();
  AppendedArrays arrays;
  std::string point_data;
  const std::size_t points = arrays.add(f.positions().data(), f.positions().size());
  if (!f.speed().empty())
    point_data = "<PointData Scalars=\"speed\">\n" +
                 data_array("Float32", "speed", 1, arrays.add(f.speed().data(), f.speed().size())) +
                 "</PointData>\n";
  std::vector<std::int32_t> connectivity(n);
  for (std::size_t i = 0; i < n; ++i) connectivity[i] = static_cast<std::int32_t>(i);
  const std::string cells = cell_arrays(arrays, connectivity, n, 1, /*VTK_VERTEX*/ 1);
  return vtu(n, n, point_data, data_array("Float32", "", 3, points), cells, arrays);
}

std::string mesh_vtu(const v1::MeshFrame& m) {
  AppendedArrays arrays;
  const std::size_t points = arrays.add(m.vertices().data(), m.vertices().size());
  const std::string point_data =
      "<PointData Normals=\"normals\">\n" +
      data_array("Float32", "normals", 3, arrays.add(m.normals().data(), m.normals().size())) +
      "</PointData>\n";
  std::vector<std::int32_t> connectivity(std::size_t{m.triangle_count()} * 3);
  std::memcpy(connectivity.data(), m.indices().data(), connectivity.size() * 4);
  const std::string cells =
      cell_arrays(arrays, connectivity, m.triangle_count(), 3, /*VTK_TRIANGLE*/ 5);
  return vtu(m.vertex_count(), m.triangle_count(), point_data,
             data_array("Float32", "", 3, points), cells, arrays);
}

std::string pvd(const std::vector<std::pair<double, std::string>>& files) {
  std::string s =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& [t, name] : files) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", t);
    s += "<DataSet timestep=\"" + std::string(buf) + "\" part=\"0\" file=\"" + name + "\"/>\n";
  }
  return s + "</Collection>\n</VTKFile>\n";
}

// --- PLY -----------------------------------------------------------------------------------------

std::string particles_ply(const v1::ParticleFrame& f) {
  const std::size_t n = f.particle_count();
  const bool speed = !f.speed().empty();
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment sph-export frame " +
                  std::to_string(f.frame()) + "\nelement vertex " + std::to_string(n) +
                  "\nproperty float x\nproperty float y\nproperty float z\n";
  if (speed) s += "property float speed\n";
  s += "end_header\n";
  const std::size_t stride = speed ? 16 : 12;
  const std::size_t head = s.size();
  s.resize(head + n * stride);
  char* out = s.data() + head;
  for (std::size_t i = 0; i < n; ++i, out += stride) {
    std::memcpy(out, f.positions().data() + i * 12, 12);
    if (speed) std::memcpy(out + 12, f.speed().data() + i * 4, 4);
  }
  return s;
}

std::string mesh_ply(const v1::MeshFrame& m) {
  const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment sph-export mesh of frame " +
                  std::to_string(m.frame()) + "\nelement vertex " + std::to_string(nv) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\n"
                  "property float ny\nproperty float nz\nelement face " +
                  std::to_string(nt) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t head = s.size();
  s.resize(head + nv * 24 + nt * 13);
  char* out = s.data() + head;
  for (std::size_t i = 0; i < nv; ++i, out += 24) {
    std::memcpy(out, m.vertices().data() + i * 12, 12);
    std::memcpy(out + 12, m.normals().data() + i * 12, 12);
  }
  for (std::size_t t = 0; t < nt; ++t, out += 13) {
    out[0] = 3;
    std::memcpy(out + 1, m.indices().data() + t * 12, 12);
  }
  return s;
}

// --- CSV -----------------------------------------------------------------------------------------

void append_float(std::string& s, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  s.append(buf, r.ptr);
}

std::string particles_csv(const v1::ParticleFrame& f) {
  const std::size_t n = f.particle_count();
  const bool speed = !f.speed().empty();
  std::vector<float> pos, sp;
  net::unpack_floats(f.positions(), pos);
  if (speed) net::unpack_floats(f.speed(), sp);
  std::string s = speed ? "x,y,z,speed\n" : "x,y,z\n";
  s.reserve(n * 48);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      append_float(s, pos[i * 3 + k]);
      s += (k < 2 || speed) ? ',' : '\n';
    }
    if (speed) {
      append_float(s, sp[i]);
      s += '\n';
    }
  }
  return s;
}

}  // namespace

ExportSummary export_recording(const rec::RecordingReader& recording, const ExportOptions& o,
                               std::ostream& progress) {
  if (o.every < 1) throw std::runtime_error("--every must be at least 1");
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) throw std::runtime_error("cannot create " + o.out_dir.string() + ": " + ec.message());

  const auto& records = recording.records();
  // Frames with speed are a superset of the plain ones: when a recording holds both, the plain
  // copies are skipped.
  bool has_speed = false;
  for (const auto& r : records) has_speed |= r.topic == net::kTopicParticlesSpeed;
  const std::string_view frame_topic = has_speed ? net::kTopicParticlesSpeed : net::kTopicParticles;
  std::vector<std::size_t> frames, meshes;
  std::size_t in_range_frames = 0, in_range_meshes = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    if (r.sim_time < o.from || r.sim_time > o.to) continue;
    if (r.topic == frame_topic && in_range_frames++ % o.every == 0) frames.push_back(i);
    if (r.topic == net::kTopicMesh && o.format != Format::csv && in_range_meshes++ % o.every == 0)
      meshes.push_back(i);
  }
  const char* ext = o.format == Format::vtu ? "vtu" : o.format == Format::ply ? "ply" : "csv";

  ExportSummary sum;
  std::vector<std::pair<double, std::string>> particle_series, mesh_series;
  std::string index = "kind,file,frame,sim_time\n";
  const std::size_t total = frames.size() + meshes.size();
  std::size_t done = 0;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto next_report = start + std::chrono::milliseconds(500);
  const auto tick = [&] {
    ++done;
    if (Clock::now() < next_report) return;
    next_report = Clock::now() + std::chrono::milliseconds(500);
    progress << "sph-export: " << done << "/" << total << " files (" << (100 * done / total)
             << "%)" << std::endl;
  };
  const auto add_index = [&](std::string_view kind, const std::string& name, std::uint64_t frame,
                             double t) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ",%llu,%.9g\n", static_cast<unsigned long long>(frame), t);
    index += std::string(kind) + "," + name + buf;
  };

  for (std::size_t i : frames) {
    v1::ParticleFrame f;
    if (!f.ParseFromString(recording.read(i)) || net::check_particle_frame(f))
      throw rec::RecordingError(recording.path().string() + ": record " + std::to_string(i) +
                                " is not a consistent particle frame");
    const std::string name = numbered("particles", sum.particle_files, ext);
    write_file(o.out_dir / name,
               o.format == Format::vtu   ? particles_vtu(f)
               : o.format == Format::ply ? particles_ply(f)
                                         : particles_csv(f),
               sum);
    particle_series.emplace_back(f.sim_time(), name);
    add_index("particles", name, f.frame(), f.sim_time());
    ++sum.particle_files;
    tick();
  }
  for (std::size_t i : meshes) {
    v1::MeshFrame m;
    if (!m.ParseFromString(recording.read(i)) || net::check_mesh_frame(m))
      throw rec::RecordingError(recording.path().string() + ": record " + std::to_string(i) +
                                " is not a consistent mesh frame");
    const std::string name = numbered("mesh", sum.mesh_files, ext);
    write_file(o.out_dir / name, o.format == Format::vtu ? mesh_vtu(m) : mesh_ply(m), sum);
    mesh_series.emplace_back(m.sim_time(), name);
    add_index("mesh", name, m.frame(), m.sim_time());
    ++sum.mesh_files;
    tick();
  }
  if (o.format == Format::vtu) {
    if (!particle_series.empty()) write_file(o.out_dir / "particles.pvd", pvd(particle_series), sum);
    if (!mesh_series.empty()) write_file(o.out_dir / "mesh.pvd", pvd(mesh_series), sum);
  }
  write_file(o.out_dir / "frames.csv", index, sum);
  return sum;
}

}  // namespace sph::exporter
