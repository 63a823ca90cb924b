// sph-export: writes the frames of a recording as VTK XML (.vtu + .pvd), PLY or CSV files.
// CLI11 lives only in this file.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <map>

#include "export.h"
#include "topics.h"

int main(int argc, char** argv) {
  sph::exporter::ExportOptions options;
  std::string file, out_dir;
  sph::exporter::Format format = sph::exporter::Format::vtu;
  const std::map<std::string, sph::exporter::Format> formats{{"vtu", sph::exporter::Format::vtu},
                                                             {"ply", sph::exporter::Format::ply},
                                                             {"csv", sph::exporter::Format::csv}};
  CLI::App app{
      "sph-export: writes the particle frames (and meshes) of a recording for other tools:\n"
      "  vtu  VTK XML, one .vtu per frame plus particles.pvd / mesh.pvd for ParaView\n"
      "  ply  binary PLY (Blender): particles as points, meshes as faces\n"
      "  csv  x,y,z,speed per particle frame (meshes are skipped)\n"
      "frames.csv in DIR lists every file with its frame counter and simulated time."};
  app.add_option("FILE", file, "recording (docs/recording.md)")->required();
  app.add_option("--format", format, "vtu, ply or csv")
      ->required()
      ->transform(CLI::CheckedTransformer(formats, CLI::ignore_case));
  app.add_option("--out", out_dir, "folder to write to (created if missing)")->required();
  app.add_option("--every", options.every, "every Nth frame")->check(CLI::PositiveNumber);
  app.add_option("--from", options.from, "first simulated time to export, s");
  app.add_option("--to", options.to, "last simulated time to export, s");
  CLI11_PARSE(app, argc, argv);
  options.format = format;
  options.out_dir = out_dir;
  if (options.from > options.to) {
    std::cerr << "sph-export: --from " << options.from << " is after --to " << options.to << "\n";
    return 2;
  }
  try {
    const sph::rec::RecordingReader recording(file);
    if (!recording.complete())
      std::cerr << "sph-export: " << file << " was not closed cleanly: exporting the "
                << recording.records().size() << " whole records\n";
    std::size_t meshes = 0;
    for (const auto& r : recording.records()) meshes += r.topic == sph::net::kTopicMesh;
    if (format == sph::exporter::Format::csv && meshes > 0)
      std::cerr << "sph-export: " << meshes << " meshes not exported (CSV holds particles only)\n";
    const auto t0 = std::chrono::steady_clock::now();
    const auto sum = sph::exporter::export_recording(recording, options, std::cerr);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sum.particle_files == 0 && sum.mesh_files == 0) {
      std::cerr << "sph-export: no frame of " << file << " lies in the time range\n";
      return 1;
    }
    std::cerr << "sph-export: wrote " << sum.particle_files << " particle files and "
              << sum.mesh_files << " mesh files (" << sum.bytes / 1e6 << " MB) to " << out_dir
              << " in " << s << " s, " << (sum.particle_files + sum.mesh_files) / s
              << " files/s\n";
  } catch (const std::exception& e) {
    std::cerr << "sph-export: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
