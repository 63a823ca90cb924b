// sph-export as a library: writes the frames of a recording (docs/recording.md) as files other
// tools read.
//   vtu: VTK XML UnstructuredGrid (VTK file formats, "XML File Formats", kitware.com), one file per
//        frame with raw appended binary arrays: particles as vertex cells with their speed as point
//        data, meshes as triangles with normals; plus particles.pvd / mesh.pvd (ParaView's
//        collection format) for the time slider.
//   ply: binary little-endian PLY (Turk 1994, "The PLY Polygon File Format"): particles as
//        vertices with a speed property, meshes as vertices, normals and triangle faces (Blender
//        imports both).
//   csv: one file per particle frame, "x,y,z,speed"; meshes are not written as CSV.
// Every format also writes frames.csv: kind, file, frame counter and simulated time of each file.
// The frames carry positions and speed only (proto/sph.proto ParticleFrame), so those are what is
// exported; density and pressure are not on the wire.
// tests/recording/export_meshio_test.py reads the files back with meshio.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <string>

#include "recording.h"

namespace sph::exporter {

enum class Format { vtu, ply, csv };

struct ExportOptions {
  Format format = Format::vtu;
  std::filesystem::path out_dir;
  std::uint32_t every = 1;  // every Nth frame in the time range (particle frames and meshes apart)
  double from = -std::numeric_limits<double>::infinity();  // simulated time, s
  double to = std::numeric_limits<double>::infinity();
};

struct ExportSummary {
  std::size_t particle_files = 0;
  std::size_t mesh_files = 0;
  std::uint64_t bytes = 0;
};

// Writes the files into options.out_dir (created if missing). Progress lines go to `progress`
// about twice a second. Throws std::runtime_error naming the file that could not be written, or
// RecordingError for a damaged record.
ExportSummary export_recording(const rec::RecordingReader& recording, const ExportOptions& options,
                               std::ostream& progress);

}  // namespace sph::exporter
