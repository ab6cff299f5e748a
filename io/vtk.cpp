// ParaView output through VTK 9's XML writers (appended raw binary, zlib-compressed), each file
// written under a temporary name and renamed into place (core/files.hpp).
#include "io/vtk.hpp"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.hpp"
#include "core/files.hpp"
#include "io/xml.hpp"

namespace auger::io {
namespace fs = std::filesystem;

namespace {

constexpr int kZlibLevel = 1;  // VTK default 5: 5 % smaller files for 60 % more CPU (bench_io)

/// Collects the messages VTK would print, so a failure becomes one exception line instead of
/// text on the terminal (and nothing reaches stdout under --json).
class VtkMessageTrap : public vtkCommand {
 public:
  static VtkMessageTrap* New() { return new VtkMessageTrap; }
  void Execute(vtkObject*, unsigned long event, void* call_data) override {
    const char* text = static_cast<const char*>(call_data);
    std::string line = text ? text : "";
    line.erase(std::remove(line.begin(), line.end(), '\n'), line.end());
    if (event == vtkCommand::ErrorEvent) errors.push_back(line);
  }
  std::string first_error() const { return errors.empty() ? "unknown VTK error" : errors.front(); }
  std::vector<std::string> errors;
};

void watch(vtkObject* object, VtkMessageTrap* trap) {
  object->AddObserver(vtkCommand::ErrorEvent, trap);
  object->AddObserver(vtkCommand::WarningEvent, trap);
}

std::size_t point_count(const fs::path& path, const std::vector<double>& xyz) {
  if (xyz.size() % 3 != 0) {
    throw RunError(fmt::format("{}: {} coordinates is not a multiple of 3 (x, y, z per point)",
                               path.string(), xyz.size()));
  }
  return xyz.size() / 3;
}

vtkSmartPointer<vtkPoints> make_points(const std::vector<double>& xyz, std::size_t n) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  std::copy(xyz.begin(), xyz.end(), static_cast<double*>(points->GetVoidPointer(0)));
  return points;
}

/// One VTK array per field; sizes checked against the number of points (cells) `n`.
void add_fields(const fs::path& path, const std::vector<Field>& fields, std::size_t n,
                const char* what, vtkDataSetAttributes* target) {
  std::set<std::string> seen;
  for (const Field& f : fields) {
    if (f.name.empty())
      throw RunError(fmt::format("{}: a {} field has no name", path.string(), what));
    if (!seen.insert(f.name).second) {
      throw RunError(fmt::format("{}: {} field '{}' is given twice", path.string(), what, f.name));
    }
    if (f.components < 1) {
      throw RunError(fmt::format("{}: {} field '{}' has {} components, expected 1 or more",
                                 path.string(), what, f.name, f.components));
    }
    const std::size_t expected = n * static_cast<std::size_t>(f.components);
    if (f.values.size() != expected) {
      throw RunError(fmt::format(
          "{}: {} field '{}' has {} values, expected {} components x {} {}s = {}", path.string(),
          what, f.name, f.values.size(), f.components, n, what, expected));
    }
    vtkNew<vtkDoubleArray> array;
    array->SetName(f.name.c_str());
    array->SetNumberOfComponents(f.components);
    array->SetNumberOfTuples(static_cast<vtkIdType>(n));
    std::copy(f.values.begin(), f.values.end(), array->GetPointer(0));
    target->AddArray(array);
  }
}

/// Cells given as one flat connectivity list with a fixed number of points per cell.
vtkSmartPointer<vtkCellArray> make_cells(const std::vector<vtkIdType>& connectivity,
                                         vtkIdType points_per_cell) {
  const auto cells = static_cast<vtkIdType>(connectivity.size()) / points_per_cell;
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(cells + 1);
  for (vtkIdType c = 0; c <= cells; ++c) offsets->SetValue(c, c * points_per_cell);
  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(connectivity.size()));
  std::copy(connectivity.begin(), connectivity.end(), conn->GetPointer(0));
  auto array = vtkSmartPointer<vtkCellArray>::New();
  array->SetData(offsets, conn);
  return array;
}

void write_polydata(const fs::path& path, vtkPolyData* data) {
  write_atomically(path, [&](const fs::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    vtkNew<VtkMessageTrap> trap;
    watch(writer, trap);
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(data);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();  // raw binary: a third smaller than base64
    writer->SetCompressorTypeToZLib();
    writer->SetCompressionLevel(kZlibLevel);
    writer->SetHeaderTypeToUInt64();  // block sizes over 4 GiB for large snapshots
    if (writer->Write() != 1 || !trap->errors.empty()) {
      throw RunError(
          fmt::format("{}: cannot write the VTK file: {}", path.string(), trap->first_error()));
    }
  });
}

std::vector<Field> fields_of(vtkDataSetAttributes* attributes) {
  std::vector<Field> fields;
  for (int a = 0; a < attributes->GetNumberOfArrays(); ++a) {
    vtkDataArray* array = attributes->GetArray(a);
    if (!array) continue;  // string or other non-numeric arrays are not ours
    Field f;
    f.name = array->GetName() ? array->GetName() : "";
    f.components = array->GetNumberOfComponents();
    const vtkIdType tuples = array->GetNumberOfTuples();
    f.values.resize(static_cast<std::size_t>(tuples) * static_cast<std::size_t>(f.components));
    for (vtkIdType t = 0; t < tuples; ++t) {
      for (int c = 0; c < f.components; ++c) {
        f.values[static_cast<std::size_t>(t) * f.components + c] = array->GetComponent(t, c);
      }
    }
    fields.push_back(std::move(f));
  }
  return fields;
}

vtkSmartPointer<vtkPolyData> read_polydata(const fs::path& path) {
  if (!fs::is_regular_file(path)) {
    throw InputError(fmt::format(
        "{}: cannot read the file: expected a VTK XML PolyData (.vtp) file", path.string()));
  }
  vtkNew<vtkXMLPolyDataReader> reader;
  vtkNew<VtkMessageTrap> trap;
  watch(reader, trap);
  if (!reader->CanReadFile(path.c_str())) {
    throw InputError(
        fmt::format("{}: not a VTK XML PolyData file: expected a .vtp file", path.string()));
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* out = reader->GetOutput();
  if (!trap->errors.empty() || !out) {
    throw InputError(
        fmt::format("{}: unreadable VTK XML PolyData: {}", path.string(), trap->first_error()));
  }
  vtkSmartPointer<vtkPolyData> data = out;
  return data;
}

std::vector<double> coordinates_of(vtkPolyData* data) {
  std::vector<double> xyz(static_cast<std::size_t>(data->GetNumberOfPoints()) * 3);
  for (vtkIdType i = 0; i < data->GetNumberOfPoints(); ++i) {
    data->GetPoint(i, &xyz[static_cast<std::size_t>(i) * 3]);
  }
  return xyz;
}

}  // namespace

void write_vtp_points(const fs::path& path, const PointCloud& points) {
  const std::size_t n = point_count(path, points.xyz);
  vtkNew<vtkPolyData> data;
  data->SetPoints(make_points(points.xyz, n));
  // One vertex cell per particle, so ParaView shows them without a Glyph filter.
  std::vector<vtkIdType> conn(n);
  for (std::size_t i = 0; i < n; ++i) conn[i] = static_cast<vtkIdType>(i);
  data->SetVerts(make_cells(conn, 1));
  add_fields(path, points.fields, n, "point", data->GetPointData());
  write_polydata(path, data);
}

void write_vtp_mesh(const fs::path& path, const SurfaceMesh& mesh) {
  const std::size_t nv = point_count(path, mesh.xyz);
  if (mesh.triangles.size() % 3 != 0) {
    throw RunError(fmt::format("{}: {} triangle indices is not a multiple of 3", path.string(),
                               mesh.triangles.size()));
  }
  const std::size_t nt = mesh.triangles.size() / 3;
  std::vector<vtkIdType> conn(mesh.triangles.size());
  for (std::size_t k = 0; k < conn.size(); ++k) {
    const int v = mesh.triangles[k];
    if (v < 0 || static_cast<std::size_t>(v) >= nv) {
      throw RunError(fmt::format("{}: triangle {} refers to vertex {}, expected 0 to {}",
                                 path.string(), k / 3, v, nv == 0 ? 0 : nv - 1));
    }
    conn[k] = v;
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(make_points(mesh.xyz, nv));
  data->SetPolys(make_cells(conn, 3));
  add_fields(path, mesh.cell_fields, nt, "cell", data->GetCellData());
  write_polydata(path, data);
}

PointCloud read_vtp_points(const fs::path& path) {
  vtkSmartPointer<vtkPolyData> data = read_polydata(path);
  PointCloud cloud;
  cloud.xyz = coordinates_of(data);
  cloud.fields = fields_of(data->GetPointData());
  return cloud;
}

SurfaceMesh read_vtp_mesh(const fs::path& path) {
  vtkSmartPointer<vtkPolyData> data = read_polydata(path);
  if (data->GetNumberOfVerts() + data->GetNumberOfLines() + data->GetNumberOfStrips() > 0) {
    throw InputError(fmt::format("{}: has vertex, line or strip cells: expected a triangle surface",
                                 path.string()));
  }
  SurfaceMesh mesh;
  mesh.xyz = coordinates_of(data);
  auto it = vtk::TakeSmartPointer(data->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
    vtkIdType size = 0;
    const vtkIdType* ids = nullptr;
    it->GetCurrentCell(size, ids);
    if (size != 3) {
      throw InputError(fmt::format("{}: cell {} has {} points: expected triangles", path.string(),
                                   it->GetCurrentCellId(), size));
    }
    for (vtkIdType k = 0; k < 3; ++k) mesh.triangles.push_back(static_cast<int>(ids[k]));
  }
  mesh.cell_fields = fields_of(data->GetCellData());
  return mesh;
}

PvdSeries::PvdSeries(fs::path pvd_path) : path_(std::move(pvd_path)) { rewrite(); }

void PvdSeries::add(double time_s, const std::string& file, int part) {
  if (file.empty() || !std::isfinite(time_s) || part < 0) {
    throw RunError(fmt::format(
        "{}: entry '{}' at time {} part {}: expected a file name, a finite time and part >= 0",
        path_.string(), file, time_s, part));
  }
  auto same = std::find_if(entries_.begin(), entries_.end(), [&](const auto& e) {
    return std::get<0>(e) == time_s && std::get<1>(e) == part;
  });
  if (same != entries_.end()) {
    std::get<2>(*same) = file;
  } else {
    entries_.emplace_back(time_s, part, file);
  }
  rewrite();
}

void PvdSeries::rewrite() const {
  std::string text =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& [t, p, f] : entries_) {
    // Shortest text that reads back to the same double, so times compare equal in ParaView.
    text += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", t, p,
                        xml_escaped(f));
  }
  text += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(path_, text);
}

}  // namespace auger::io
