// shape-terra-harness: reads a mesh with OpenMesh, hands it to shape-terra through
// st_mesh_from_arrays, recognizes its features with a progress line on stderr, and prints the
// report (report-v1 JSON) on stdout. It proves the C interface from a real C++ host.
//
//   shape-terra-harness MESH [--eigenpairs N] [--eigen-tol TOL] [--t-min T] [--t-max T]
//                            [--t-step T] [--mu MU]
//                            [--similarity S] [--levels A,B,...] [--refine auto|always|never]
//                            [--edge-length L] [--no-intrinsic-delaunay] [--seed N]
//                            [--method rims|paper] [--skip-heat] [--param NAME=VALUE]...
//                            [--quiet] [--features]
//   shape-terra-harness [flags] --print-params   the parameters (with the flags) as JSON
//
//   shape-terra-harness --from-json REPORT [--features]   a saved report-v1 JSON, read back
//                                                         through st_report_from_json
//
// With --features it prints, instead of the report, what the C++ wrapper (shape_terra.hpp)
// reads of each feature's machining fields, of the base and of the patterns, as JSON shaped
// like the report's own (absent fields left out), so that a test can compare the two.
//
// The flags are those of `shape-terra recognize`, and each is the library parameter of that
// name: the harness keeps no defaults of its own. Exit status: 0 on success, 1 for a usage
// error, 2 when OpenMesh cannot read the file, 3 when recognition fails (the library's status
// and message are printed on stderr).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "shape_terra.hpp"

#include <cctype>
#include <fstream>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

// Double-precision points: OpenMesh's readers parse single precision, which a double holds
// exactly, so nothing is lost on the way to the library.
struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
};
typedef OpenMesh::TriMesh_ArrayKernelT<Traits> TriMesh;

// A JSON string literal (the names the library hands out are plain text).
std::string quote(const std::string &s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

// A double as JSON, to 17 significant digits so that it reads back to the same value.
std::string num(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return buf;
}

template <typename T> std::string list(const std::vector<T> &v) {
    std::string out = "[";
    for (std::size_t k = 0; k < v.size(); ++k) {
        out += (k ? "," : "") + std::to_string(v[k]);
    }
    return out + "]";
}

// The machining fields as the wrapper reads them, in the report's shape (--features).
std::string machining_json(const shape_terra::report &report) {
    std::string out = "{\"features\":[";
    for (std::size_t i = 0; i < report.feature_count(); ++i) {
        shape_terra::feature f = report.feature(i);
        out += (i ? "," : "") + std::string("{\"id\":") + std::to_string(f.id) +
               ",\"kind\":" + quote(f.kind_name);
        if (f.feature_class) {
            out += ",\"class\":" + quote(f.class_name);
        }
        if (f.open_ends) {
            out += ",\"open_ends\":" + std::to_string(*f.open_ends);
        }
        if (f.hole) {
            const auto &h = *f.hole;
            static const char *bottoms[] = {"flat", "cone", "through"};
            out += ",\"hole\":{\"type\":" + quote(h.type_name) + ",\"diameter\":" +
                   num(h.diameter) + ",\"depth\":" + num(h.depth) + ",\"bottom\":" +
                   quote(bottoms[h.bottom]);
            if (h.tip_angle_deg) {
                out += ",\"tip_angle_deg\":" + num(*h.tip_angle_deg);
            }
            if (h.counterbore) {
                out += ",\"counterbore\":{\"diameter\":" + num((*h.counterbore)[0]) +
                       ",\"depth\":" + num((*h.counterbore)[1]) + "}";
            }
            if (h.countersink) {
                out += ",\"countersink\":{\"diameter\":" + num((*h.countersink)[0]) +
                       ",\"angle_deg\":" + num((*h.countersink)[1]) + "}";
            }
            if (!h.standard.empty()) {
                out += ",\"standard\":" + quote(h.standard);
            }
            out += "}";
        }
        if (f.edge_blend) {
            out += ",\"blend\":{\"size\":" + num(f.edge_blend->size) + ",\"length\":" +
                   num(f.edge_blend->length) + ",\"angle_deg\":" + num(f.edge_blend->angle_deg) +
                   "}";
        }
        if (f.triangles) {
            const auto &t = *f.triangles;
            out += ",\"triangles\":{\"wall\":" + list(t.wall) + ",\"floor\":" + list(t.floor) +
                   ",\"cap\":" + list(t.cap) + ",\"blend\":" + list(t.blend) + "}";
        }
        out += "}";
    }
    out += "]";
    if (auto b = report.base()) {
        out += ",\"base\":{\"kind\":" + quote(b->kind_name) + ",\"direction\":[" +
               num(b->direction[0]) + "," + num(b->direction[1]) + "," + num(b->direction[2]) +
               "],\"height\":" + num(b->height) + ",\"cross_section\":{\"shape\":" +
               quote(b->shape) + ",\"area\":" + num(b->area) + "},\"triangles\":{\"side\":" +
               list(b->side) + ",\"end\":" + list(b->end) + "}}";
    }
    out += ",\"patterns\":[";
    auto patterns = report.patterns();
    for (std::size_t k = 0; k < patterns.size(); ++k) {
        out += (k ? "," : "") + std::string("{\"kind\":") + quote(patterns[k].kind) +
               ",\"features\":" + list(patterns[k].features) +
               ",\"count\":" + std::to_string(patterns[k].count) + "}";
    }
    return out + "]}";
}

[[noreturn]] void usage(const std::string &why) {
    std::cerr << "shape-terra-harness: " << why << "\n"
              << "usage: shape-terra-harness MESH [--eigenpairs N] [--eigen-tol TOL] "
                 "[--t-min T] [--t-max T] "
                 "[--t-step T] [--mu MU] [--similarity S] [--levels A,B,...] "
                 "[--refine auto|always|never] [--edge-length L] [--no-intrinsic-delaunay] "
                 "[--seed N] [--method rims|paper] [--skip-heat] [--param NAME=VALUE]... "
                 "[--print-params] [--quiet] [--features] [--from-json REPORT]\n";
    std::exit(1);
}

} // namespace

int main(int argc, char **argv) {
    if (argc < 2) {
        usage("no mesh given");
    }
    std::string path;
    bool quiet = false;
    bool print_params = false;
    bool features = false;
    std::string from_json;
    try {
        // Every flag names a library parameter; its value goes to the library as JSON
        // (st_params_set_json), so names, checks and defaults are the library's own.
        shape_terra::params params;
        // Numbers, lists and booleans pass as they are; a word (auto, never, rims) as a string.
        auto json_text = [](std::string v) {
            bool bare = !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) ||
                                       v[0] == '-' || v[0] == '.' || v[0] == '[' || v[0] == '"' ||
                                       v == "true" || v == "false" || v == "null");
            return bare ? v : "\"" + v + "\"";
        };
        // The library's name of each flag that takes a value.
        const std::pair<const char *, const char *> named[] = {
            {"--eigenpairs", "eigenpairs"}, {"--eigen-tol", "eigen_tol"}, {"--t-min", "t_min"},
            {"--t-max", "t_max"},           {"--t-step", "t_step"},       {"--mu", "mu"},
            {"--similarity", "similarity"}, {"--refine", "refine"},       {"--edge-length", "edge_length"},
            {"--seed", "seed"},             {"--method", "method"},
        };
        for (int i = 1; i < argc; ++i) {
            std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) {
                    usage(a + " needs a value");
                }
                return argv[++i];
            };
            const char *name = nullptr;
            for (const auto &[flag, param] : named) {
                if (a == flag) {
                    name = param;
                }
            }
            if (name != nullptr) {
                params.set(name, json_text(value()));
            } else if (a == "--levels") {
                params.set("similarity_levels", "[" + value() + "]");
            } else if (a == "--param") {
                std::string nv = value();
                auto eq = nv.find('=');
                if (eq == std::string::npos) {
                    usage("--param takes NAME=VALUE");
                }
                params.set(nv.substr(0, eq), json_text(nv.substr(eq + 1)));
            } else if (a == "--no-intrinsic-delaunay") {
                params.intrinsic_delaunay(false);
            } else if (a == "--skip-heat") {
                params.skip_heat(true);
            } else if (a == "--print-params") {
                print_params = true;
            } else if (a == "--from-json") {
                from_json = value();
            } else if (a == "--features") {
                features = true;
            } else if (a == "--quiet") {
                quiet = true;
            } else if (!a.empty() && a[0] == '-') {
                usage("unknown flag " + a);
            } else if (path.empty()) {
                path = a;
            } else {
                usage("more than one mesh given");
            }
        }
        if (print_params) {
            std::cout << params.json() << "\n";
            return 0;
        }
        if (!from_json.empty()) {
            std::ifstream in(from_json, std::ios::binary);
            if (!in) {
                std::cerr << "shape-terra-harness: " << from_json << ": cannot read this file\n";
                return 2;
            }
            std::stringstream text;
            text << in.rdbuf();
            shape_terra::report report = shape_terra::report::from_json(text.str());
            std::cout << (features ? machining_json(report) : std::string(report.json())) << "\n";
            return 0;
        }
        if (path.empty()) {
            usage("no mesh given");
        }

        TriMesh om;
        OpenMesh::IO::Options options;
        if (!OpenMesh::IO::read_mesh(om, path, options)) {
            std::cerr << "shape-terra-harness: " << path << ": OpenMesh cannot read this file\n";
            return 2;
        }
        std::vector<double> xyz;
        xyz.reserve(3 * om.n_vertices());
        for (auto vh : om.vertices()) {
            const auto &p = om.point(vh);
            xyz.insert(xyz.end(), {p[0], p[1], p[2]});
        }
        std::vector<std::uint32_t> tri;
        tri.reserve(3 * om.n_faces());
        for (auto fh : om.faces()) {
            for (auto vh : om.fv_range(fh)) {
                tri.push_back(static_cast<std::uint32_t>(vh.idx()));
            }
        }
        shape_terra::mesh mesh = shape_terra::mesh::from_arrays(xyz, tri);
        if (!quiet) {
            std::cerr << "shape-terra " << shape_terra::version() << ": " << path << ", "
                      << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
                      << " triangles (read by OpenMesh)\n";
        }
        shape_terra::report report = shape_terra::recognize(
            mesh, params, [quiet](std::string_view stage, double fraction) {
                if (!quiet) {
                    std::fprintf(stderr, "\r%-10.*s %3.0f%%", static_cast<int>(stage.size()),
                                 stage.data(), 100.0 * fraction);
                    std::fflush(stderr);
                }
                return true;
            });
        if (!quiet) {
            std::fprintf(stderr, "\r%-10s 100%%\n%zu features\n", "done", report.feature_count());
        }
        std::cout << (features ? machining_json(report) : std::string(report.json())) << "\n";
        return 0;
    } catch (const shape_terra::error &e) {
        if (!quiet) {
            std::fputc('\n', stderr);
        }
        std::cerr << "shape-terra-harness: " << (path.empty() ? "" : path + ": ") << e.what()
                  << " (status " << static_cast<int>(e.status()) << ")\n";
        return 3;
    }
}
