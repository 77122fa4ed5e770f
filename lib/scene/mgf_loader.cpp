// MGF (Materials and Geometry Format, G. Ward, 1995) scene loading: the loader context walks
// the entities of a file and its includes (mgf_lexer.h), keeps the current vertex, colour,
// material, transform and object contexts (mgf_entities.h) and adds faces and tessellated
// primitives (mgf_primitives.h) to the Scene, one copy per instance transform.
//
// Supported: v/p/n vertex contexts (with `=` and `= template` forms), f faces (any vertex
// count, holes given by seams), c/cxy/cspec/cct/cmix colour contexts, m/rd/rs/td/ts/ed/sides/ir
// material contexts, hierarchical o objects, xf transforms (-t -rx -ry -rz -s -mx -my -mz -i -a),
// i includes with an optional transform, and the primitives sph, cyl, cone, ring, torus and
// prism, tessellated at MgfOptions::sphere_segments. Unsupported: ies (warned), transmission
// (td/ts, warned once) and the index of refraction (ignored). Vertex normals (`n`) on every
// vertex of a face, and the exact normals of curved primitives, become shading normals.
//
// Colour and unit conversions: see mgf_entities.h.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>
#include <string_view>
#include <unordered_map>

#include "geometry/triangulate.h"
#include "scene/loader.h"
#include "scene/mgf_entities.h"
#include "scene/mgf_lexer.h"
#include "scene/mgf_prescan.h"
#include "scene/mgf_primitives.h"

namespace wavelux::mgf {
namespace {

// The most copies nested xf arrays may make of their contents.
constexpr std::size_t kMaxInstances = 1000000;

namespace fs = std::filesystem;

// Maps keyed by name that can be searched with a string_view (no allocation per lookup).
struct NameHash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept {
        return std::hash<std::string_view>{}(s);
    }
};
template <typename T>
using NameMap = std::unordered_map<std::string, T, NameHash, std::equal_to<>>;

template <typename T>
T& Slot(NameMap<T>& map, std::string_view key) {
    auto it = map.find(key);
    if (it == map.end()) it = map.emplace(std::string(key), T{}).first;
    return it->second;
}

class Loader {
  public:
    Loader(Scene& scene, const MgfOptions& options) : scene_(scene), options_(options) {
        if (options_.sphere_segments < 3)
            throw SettingsError(fmt::format("MGF sphere_segments must be at least 3 (got {})",
                                            options_.sphere_segments));
        xforms_.push_back({Xform{}});
        unnamed_material_ = std::make_unique<MgfMaterial>();
        material_ = unnamed_material_.get();
        color_ = &unnamed_color_;
        vertex_ = &unnamed_vertex_;
    }

    void LoadFile(const fs::path& path, const SourceLocation& from) {
        std::error_code ec;
        const fs::path canonical = fs::weakly_canonical(path, ec);
        for (const fs::path& open : include_stack_) {
            if (open == canonical) {
                throw SceneError(from,
                                 fmt::format("include cycle: '{}' includes itself", path.string()));
            }
        }
        Lexer in(path);
        if (!in.ok()) {
            if (from.file.empty()) throw SceneError({path.string(), 0, {}}, "cannot open file");
            throw SceneError(from,
                             fmt::format("included file '{}' cannot be opened", path.string()));
        }
        include_stack_.push_back(canonical);
        const std::string file = path.string();
        const std::string stem = path.stem().string();
        const std::size_t xf_depth = xforms_.size(), o_depth = objects_.size();
        ++name_version_;  // the surface name depends on the file
        // Room for the faces and, as MGF materials are two-sided by default, their back copies:
        // the surface list is allocated once instead of growing (untouched capacity costs
        // address space, not memory).
        // The first file's estimate includes its included files.
        if (include_stack_.size() == 1) {
            const std::size_t estimate = EstimateSurfaces(path, Segments(), 16);
            scene_.ReserveSurfaces(2 * (estimate + estimate / 16));
        }
        int unknown = 0;
        std::string unknown_names;

        SourceLocation at{file, 0, {}};  // one per file; only the line changes
        Line line;
        while (in.Next(line)) {
            at.line = line.number;
            if (!Entity(line, at, path, stem, xf_depth, o_depth)) {
                ++unknown;
                if (unknown <= 5) {
                    unknown_names += unknown > 1 ? ", " : "";
                    unknown_names += line.tokens[0];
                }
            }
        }
        if (unknown > 0 && warned_.insert(file).second) {  // once per file, not per include
            scene_.warnings.push_back(
                fmt::format("{}: skipped {} line(s) with unknown MGF entities ({}{})", file,
                            unknown, unknown_names, unknown > 5 ? ", ..." : ""));
        }
        if (xforms_.size() != xf_depth || objects_.size() != o_depth) {
            if (warned_.insert(file + "#unbalanced").second)
                scene_.warnings.push_back(
                    fmt::format("{}: unbalanced xf or o contexts at the end of the file", file));
            xforms_.resize(xf_depth);
            objects_.resize(o_depth);
            ++name_version_;
        }
        include_stack_.pop_back();
    }

    void Finish() {
        if (transmission_materials_ > 0) {
            scene_.warnings.push_back(
                fmt::format("{}: transmission (td/ts) is not modelled; ignored in {} material(s)",
                            root_, transmission_materials_));
        }
        if (!clamped_.empty()) {
            scene_.warnings.push_back(fmt::format(
                "{}: {} material(s) had reflectances outside [0, 1) (rd + rs ≥ 1 or out-of-gamut "
                "colour) and were clamped: {}",
                root_, clamped_count_, clamped_));
        }
    }

    std::string root_;

  private:
    // Handles one entity; false when it is unknown.
    bool Entity(const Line& l, const SourceLocation& at, const fs::path& path,
                const std::string& stem, std::size_t xf_depth, std::size_t o_depth) {
        const std::string_view e = l.tokens[0];
        const auto& t = l.tokens;
        auto num = [&](std::size_t i) { return Number(t[i], at); };
        // The commonest entities (v, p, f) come first.
        if (e == "v") {
            Context(l, at, vertices_, unnamed_vertex_, vertex_, "vertex");
        } else if (e == "f") {
            CheckArgs(l, at, 3, std::size_t(-1));
            face_.clear();
            face_normals_.clear();
            bool normals = true;  // every vertex has an `n`: the face is smooth-shaded
            for (std::size_t i = 1; i < t.size(); ++i) {
                const Vertex& v = Find(t[i], at);
                face_.push_back(v.p);
                face_normals_.push_back(v.n);
                normals = normals && v.has_normal;
            }
            if (!normals) face_normals_.clear();
            EmitOne(face_, face_normals_, at, stem);
        } else if (e == "p" || e == "n") {
            CheckArgs(l, at, 3, 3);
            const Vec3 v{num(1), num(2), num(3)};
            if (e == "p") {
                vertex_->p = v;
            } else {
                vertex_->n = v;
                vertex_->has_normal = Length(v) > 0;
            }
        } else if (e == "c") {
            Context(l, at, colors_, unnamed_color_, color_, "colour");
        } else if (e == "cxy") {
            CheckArgs(l, at, 2, 2);
            const double x = num(1), y = num(2);
            if (x >= 0 && y > 0 && x + y <= 1) {
                color_->xyz = ChromaticityXyz(x, y);
            } else {  // real files contain e.g. "cxy 0 0": keep going with neutral grey
                if (warned_.insert(at.ToString()).second)
                    scene_.warnings.push_back(
                        fmt::format("{}: invalid chromaticity ({}, {}); using neutral grey",
                                    at.ToString(), x, y));
                color_->xyz = {1, 1, 1};
            }
        } else if (e == "cspec") {
            CheckArgs(l, at, 4, std::size_t(-1));
            const double lo = num(1), hi = num(2);
            std::vector<double> v;
            for (std::size_t i = 3; i < t.size(); ++i) v.push_back(num(i));
            if (!(hi > lo)) throw SceneError(at, "cspec needs l_max > l_min");
            SetSpectrum(at, SampledSpectrumXyz(lo, hi, v));
        } else if (e == "cct") {
            CheckArgs(l, at, 1, 1);
            const double temp = num(1);
            if (!(temp > 0)) throw SceneError(at, "cct needs a positive temperature");
            SetSpectrum(at, BlackbodyXyz(temp));
        } else if (e == "cmix") {
            if (t.size() < 3 || t.size() % 2 == 0)
                throw SceneError(at, fmt::format("'cmix' takes weight/colour pairs, got {} "
                                                 "argument(s)",
                                                 t.size() - 1));
            Vec3 sum{};
            for (std::size_t i = 1; i + 1 < t.size(); i += 2) {
                const auto it = colors_.find(t[i + 1]);
                if (it == colors_.end())
                    throw SceneError(at, fmt::format("undefined colour '{}'", t[i + 1]));
                sum += it->second.xyz * num(i);
            }
            SetSpectrum(at, sum);
        } else if (e == "m") {
            MaterialContext(l, at);
        } else if (e == "rd" || e == "td" || e == "ed") {
            CheckArgs(l, at, 1, 1);
            const double v = num(1);
            if (v < 0) throw SceneError(at, fmt::format("'{}' must be non-negative", e));
            Touch();
            if (e == "rd") {
                material_->rd = v;
                material_->rd_color = *color_;
            } else if (e == "td") {
                material_->td = v;
            } else {
                material_->ed = v;
                material_->ed_color = *color_;
            }
        } else if (e == "rs" || e == "ts") {
            CheckArgs(l, at, 2, 2);
            const double v = num(1), a = num(2);
            if (v < 0 || a < 0)
                throw SceneError(at, fmt::format("'{}' values must be non-negative", e));
            Touch();
            if (e == "rs") {
                material_->rs = v;
                material_->alpha = a;
                material_->rs_color = *color_;
            } else {
                material_->ts = v;
            }
        } else if (e == "sides") {
            CheckArgs(l, at, 1, 1);
            if (t[1] != "1" && t[1] != "2") throw SceneError(at, "'sides' must be 1 or 2");
            Touch();
            material_->sides = t[1] == "1" ? 1 : 2;
        } else if (e == "ir") {
            CheckArgs(l, at, 2, 2);
            num(1), num(2);  // validated; refraction is not modelled
        } else if (e == "o") {
            if (t.size() == 1) {
                if (objects_.size() <= o_depth)
                    scene_.warnings.push_back(at.ToString() + ": 'o' end without a begin");
                else
                    objects_.pop_back();
                ++name_version_;
            } else {
                CheckArgs(l, at, 1, 1);
                objects_.emplace_back(t[1]);
                ++name_version_;
            }
        } else if (e == "xf") {
            if (t.size() == 1) {
                if (xforms_.size() <= xf_depth)
                    scene_.warnings.push_back(at.ToString() + ": 'xf' end without a begin");
                else
                    xforms_.pop_back();
            } else {
                PushXform(t, 1, at);
            }
        } else if (e == "i") {
            CheckArgs(l, at, 1, std::size_t(-1));
            fs::path inc(t[1]);
            if (inc.is_absolute())
                throw SceneError(at, fmt::format("include path '{}' must be relative", t[1]));
            inc = path.parent_path() / inc;
            if (!fs::exists(inc))
                throw SceneError(at,
                                 fmt::format("included file '{}' does not exist", inc.string()));
            const bool has_xf = t.size() > 2;
            if (has_xf) PushXform(t, 2, at);
            LoadFile(inc, at);
            if (has_xf) xforms_.pop_back();
            ++name_version_;  // back in this file
        } else if (e == "ies") {
            if (warned_.insert(at.ToString()).second)
                scene_.warnings.push_back(fmt::format(
                    "{}: 'ies' luminaires are unsupported in MGF files; skipped", at.ToString()));
        } else if (e == "sph") {
            CheckArgs(l, at, 2, 2);
            Emit(TessellateSphere(Find(t[1], at).p, num(2), Segments(), at), at, stem);
        } else if (e == "cyl") {
            CheckArgs(l, at, 3, 3);
            const double r = num(2);
            Emit(TessellateCone(Find(t[1], at).p, r, Find(t[3], at).p, r, Segments(), at), at,
                 stem);
        } else if (e == "cone") {
            CheckArgs(l, at, 4, 4);
            Emit(TessellateCone(Find(t[1], at).p, num(2), Find(t[3], at).p, num(4), Segments(), at),
                 at, stem);
        } else if (e == "ring") {
            CheckArgs(l, at, 3, 3);
            Emit(TessellateRing(Find(t[1], at), num(2), num(3), Segments(), at), at, stem);
        } else if (e == "torus") {
            CheckArgs(l, at, 3, 3);
            Emit(TessellateTorus(Find(t[1], at), num(2), num(3), Segments(), at), at, stem);
        } else if (e == "prism") {
            CheckArgs(l, at, 4, std::size_t(-1));
            std::vector<Vec3> pts;
            for (std::size_t i = 1; i + 1 < t.size(); ++i) pts.push_back(Find(t[i], at).p);
            Emit(TessellatePrism(pts, num(t.size() - 1), at), at, stem);
        } else {
            return false;
        }
        return true;
    }

    // v/c contexts: "v", "v id", "v id =", "v id = template".
    template <typename T>
    void Context(const Line& l, const SourceLocation& at, NameMap<T>& map, T& unnamed, T*& current,
                 const char* kind) {
        const auto& t = l.tokens;
        CheckArgs(l, at, 0, 3);
        if (t.size() == 1) {
            unnamed = T{};
            current = &unnamed;
            return;
        }
        if (t.size() == 2) {
            const auto it = map.find(t[1]);
            if (it == map.end()) throw SceneError(at, fmt::format("undefined {} '{}'", kind, t[1]));
            current = &it->second;
            return;
        }
        if (t[2] != "=") throw SceneError(at, fmt::format("expected '=' after '{}'", t[1]));
        T value{};
        if (t.size() == 4) {
            const auto it = map.find(t[3]);
            if (it == map.end()) throw SceneError(at, fmt::format("undefined {} '{}'", kind, t[3]));
            value = it->second;
        }
        T& slot = Slot(map, t[1]);
        slot = value;
        current = &slot;
    }

    void MaterialContext(const Line& l, const SourceLocation& at) {
        const auto& t = l.tokens;
        CheckArgs(l, at, 0, 3);
        if (t.size() == 1) {
            unnamed_material_ = std::make_unique<MgfMaterial>();
            material_ = unnamed_material_.get();
            material_->origin = at;
            material_name_.clear();
            return;
        }
        if (t.size() == 2) {
            const auto it = materials_.find(t[1]);
            if (it == materials_.end())
                throw SceneError(at, fmt::format("undefined material '{}'", t[1]));
            material_ = &it->second;
            material_name_ = std::string(t[1]);
            return;
        }
        if (t[2] != "=") throw SceneError(at, fmt::format("expected '=' after '{}'", t[1]));
        MgfMaterial value;
        if (t.size() == 4) {
            const auto it = materials_.find(t[3]);
            if (it == materials_.end())
                throw SceneError(at, fmt::format("undefined material '{}'", t[3]));
            value = it->second;
        }
        MgfMaterial& slot = Slot(materials_, t[1]);
        const int version = slot.version;
        slot = value;
        slot.index = -1;  // a (re)definition is a new wavelux material
        slot.version = version + 1;
        material_ = &slot;
        material_name_ = std::string(t[1]);
        slot.origin = at;
    }

    void Touch() {
        if (material_->index >= 0) {
            material_->index = -1;
            material_->version++;
        }
    }

    void SetSpectrum(const SourceLocation& at, const Vec3& xyz) {
        if (!(xyz.y > 0)) throw SceneError(at, "colour has zero or negative luminance");
        color_->xyz = xyz / xyz.y;
    }

    const Vertex& Find(std::string_view name, const SourceLocation& at) const {
        const auto it = vertices_.find(name);
        if (it == vertices_.end()) throw SceneError(at, fmt::format("undefined vertex '{}'", name));
        return it->second;
    }

    // The wavelux material for the current MGF material, created on first use.
    std::uint32_t CurrentMaterial(const SourceLocation& at) {
        MgfMaterial& mm = *material_;
        if (mm.index >= 0) return std::uint32_t(mm.index);
        std::string base = material_name_.empty() ? "mgf.unnamed" : material_name_;
        std::string name = base;
        for (int k = 2; scene_.FindMaterial(name) >= 0; ++k) name = fmt::format("{}~{}", base, k);
        bool clamped = false;
        Material m = ToMaterial(mm, clamped);
        m.name = name;
        m.origin = mm.origin.file.empty() ? at : mm.origin;
        // Files often redefine a material with identical values; reuse the earlier one.
        std::vector<std::uint32_t>& made = made_[base];
        for (std::uint32_t k : made) {
            if (Same(scene_.materials[k], m)) {
                mm.index = k;
                return k;
            }
        }
        if (clamped) {
            ++clamped_count_;
            if (clamped_count_ <= 5) clamped_ += (clamped_count_ > 1 ? ", " : "") + name;
            if (clamped_count_ == 6) clamped_ += ", ...";
        }
        if (mm.td > 0 || mm.ts > 0) ++transmission_materials_;
        mm.index = scene_.AddMaterial(std::move(m));
        made.push_back(std::uint32_t(mm.index));
        return std::uint32_t(mm.index);
    }

    static bool Same(const Material& a, const Material& b) {
        if (!(a.diffuse == b.diffuse) || !(a.emission == b.emission) ||
            a.two_sided != b.two_sided || bool(a.ward) != bool(b.ward))
            return false;
        return !a.ward ||
               (a.ward->specular == b.ward->specular && a.ward->alpha_x == b.ward->alpha_x &&
                a.ward->alpha_y == b.ward->alpha_y);
    }

    // Parses transform arguments t[first..] into a list of instance transforms and pushes
    // their composition with the enclosing context.
    void PushXform(const std::vector<std::string_view>& t, std::size_t first,
                   const SourceLocation& at) {
        struct Block {
            Xform x;
            int count = 1;
            bool array = false;
        };
        std::vector<Block> blocks(1);
        auto need = [&](std::size_t i, std::size_t n) {
            if (i + n >= t.size())
                throw SceneError(at, fmt::format("transform flag '{}' needs {} value(s)", t[i], n));
        };
        for (std::size_t i = first; i < t.size(); ++i) {
            const std::string_view f = t[i];
            Xform a;
            if (f == "-t") {
                need(i, 3);
                a.t = {Number(t[i + 1], at), Number(t[i + 2], at), Number(t[i + 3], at)};
                i += 3;
            } else if (f == "-rx" || f == "-ry" || f == "-rz") {
                need(i, 1);
                a = Rotation(f[2] - 'x', Number(t[++i], at));
            } else if (f == "-s") {
                need(i, 1);
                const double s = Number(t[++i], at);
                if (s == 0) throw SceneError(at, "transform scale must be non-zero");
                for (int k = 0; k < 3; ++k) a.m[k][k] = s;
                a.det = s > 0 ? 1 : -1;
            } else if (f == "-mx" || f == "-my" || f == "-mz") {
                a.m[f[2] - 'x'][f[2] - 'x'] = -1;
                a.det = -1;
            } else if (f == "-i" || f == "-a") {
                need(i, 1);
                const double n = Number(t[++i], at);
                if (n < 1 || n != std::floor(n) || n > 100000)
                    throw SceneError(at, fmt::format("'{}' needs a positive integer", f));
                blocks.push_back({Xform{}, int(n), f == "-a"});
                continue;
            } else {
                throw SceneError(at, fmt::format("unknown transform flag '{}'", f));
            }
            blocks.back().x = Then(blocks.back().x, a);
        }
        // The instances these arrays make within the enclosing ones, bounded before any is made.
        double instances = double(xforms_.back().size());
        for (const Block& b : blocks)
            if (b.array) instances *= b.count;
        if (instances > double(kMaxInstances))
            throw SceneError(at, fmt::format("transform arrays would make {:.3g} copies, more than "
                                             "the {} allowed",
                                             instances, kMaxInstances));
        std::vector<Xform> local{Xform{}};
        for (const Block& b : blocks) {
            std::vector<Xform> next;
            if (b.array) {
                for (const Xform& e : local) {
                    Xform x = e;
                    for (int k = 0; k < b.count; ++k) {
                        next.push_back(x);
                        x = Then(x, b.x);
                    }
                }
            } else {
                for (Xform x : local) {
                    for (int k = 0; k < b.count; ++k) x = Then(x, b.x);
                    next.push_back(x);
                }
            }
            local = std::move(next);
        }
        std::vector<Xform> combined;
        for (const Xform& outer : xforms_.back())
            for (const Xform& inner : local) combined.push_back(Then(inner, outer));
        xforms_.push_back(std::move(combined));
    }

    // "object.sub.part" from the enclosing `o` contexts, else the file's stem; cached until
    // the objects or the file change.
    const std::string& SurfaceName(const std::string& stem) {
        if (name_cached_ != name_version_ || (objects_.empty() && surface_name_ != stem)) {
            surface_name_.clear();
            for (const std::string& o : objects_) {
                if (!surface_name_.empty()) surface_name_ += '.';
                surface_name_ += o;
            }
            if (objects_.empty()) surface_name_ = stem;
            name_cached_ = name_version_;
        }
        return surface_name_;
    }

    // Adds polygons given in untransformed coordinates (with their vertex normals, if any),
    // once per instance transform.
    void Emit(const Polygons& polys, const SourceLocation& at, const std::string& stem) {
        const std::uint32_t mat = CurrentMaterial(at);
        const std::string& name = SurfaceName(stem);
        static const std::vector<Vec3> flat;
        for (const Xform& x : xforms_.back())
            for (std::size_t i = 0; i < polys.polygons.size(); ++i)
                AddPlaced(polys.polygons[i], polys.normals.empty() ? flat : polys.normals[i], x,
                          mat, name, at);
    }
    void EmitOne(const std::vector<Vec3>& poly, const std::vector<Vec3>& normals,
                 const SourceLocation& at, const std::string& stem) {
        const std::uint32_t mat = CurrentMaterial(at);
        const std::string& name = SurfaceName(stem);
        for (const Xform& x : xforms_.back()) AddPlaced(poly, normals, x, mat, name, at);
    }

    // `normals`: none, or one per vertex (transformed as directions: MGF transforms are
    // similarities, so they stay perpendicular to the surface).
    void AddPlaced(const std::vector<Vec3>& poly, const std::vector<Vec3>& normals, const Xform& x,
                   std::uint32_t mat, const std::string& name, const SourceLocation& at) {
        placed_.clear();
        placed_normals_.clear();
        for (const Vec3& p : poly) placed_.push_back(x.Point(p));
        for (const Vec3& n : normals) placed_normals_.push_back(x.Dir(n));
        // A mirroring transform reverses the winding; restore the orientation.
        if (x.det < 0) {
            std::reverse(placed_.begin(), placed_.end());
            std::reverse(placed_normals_.begin(), placed_normals_.end());
        }
        AddFace(placed_, placed_normals_, mat, name, at);
    }

    void AddFace(const std::vector<Vec3>& v, const std::vector<Vec3>& normals, std::uint32_t mat,
                 const std::string& name, const SourceLocation& at) {
        // Drop consecutive duplicates (including last == first), with their normals.
        std::vector<Vec3>& u = unique_;
        std::vector<Vec3>& un = unique_normals_;
        u.clear();
        un.clear();
        for (std::size_t i = 0; i < v.size(); ++i)
            if (u.empty() || !(u.back() == v[i])) {
                u.push_back(v[i]);
                if (!normals.empty()) un.push_back(normals[i]);
            }
        while (u.size() > 1 && u.front() == u.back()) {
            u.pop_back();
            if (!un.empty()) un.pop_back();
        }
        if (u.size() < 3) {
            scene_.warnings.push_back(
                fmt::format("{}: dropped degenerate face '{}'", at.ToString(), name));
            return;
        }
        // Keep room for every surface's back copy too (MGF materials are two-sided by default),
        // so neither growth nor Finalize copies the list; usually the estimate in LoadFile
        // already covers it.
        const std::size_t pieces = u.size() - 2, size = scene_.surfaces.size();
        if (2 * (size + pieces) > scene_.surfaces.capacity())
            scene_.ReserveSurfaces(size + 2 * pieces);
        bool repeated = false;
        for (std::size_t i = 0; i < u.size() && !repeated; ++i)
            for (std::size_t j = i + 1; j < u.size(); ++j)
                if (u[i] == u[j]) {
                    repeated = true;
                    break;
                }
        if (u.size() <= 4 && !repeated) {
            scene_.AddPolygon(u, mat, name, at, un);
            return;
        }
        for (const auto& tri : Triangulate(u)) {
            const Vec3 n[3] = {un.empty() ? Vec3{} : un[tri[0]], un.empty() ? Vec3{} : un[tri[1]],
                               un.empty() ? Vec3{} : un[tri[2]]};
            scene_.AddPolygon({u[tri[0]], u[tri[1]], u[tri[2]]}, mat, name, at,
                              un.empty() ? std::span<const Vec3>{} : std::span<const Vec3>(n));
        }
    }

    int Segments() const { return options_.sphere_segments; }

    Scene& scene_;
    MgfOptions options_;
    std::vector<fs::path> include_stack_;
    std::vector<std::vector<Xform>> xforms_;  // per level: every instance transform
    std::vector<std::string> objects_;
    NameMap<Vertex> vertices_;
    NameMap<Color> colors_;
    NameMap<MgfMaterial> materials_;
    Vertex unnamed_vertex_;
    Color unnamed_color_;
    std::unique_ptr<MgfMaterial> unnamed_material_;
    Vertex* vertex_ = nullptr;
    Color* color_ = nullptr;
    MgfMaterial* material_ = nullptr;
    std::string material_name_;
    std::vector<Vec3> face_, placed_, unique_;  // scratch polygons (no allocation per face)
    std::vector<Vec3> face_normals_, placed_normals_, unique_normals_;  // and their normals
    std::string surface_name_;                                          // SurfaceName's cache
    std::uint64_t name_version_ = 1, name_cached_ = 0;
    std::unordered_map<std::string, std::vector<std::uint32_t>> made_;
    std::set<std::string> warned_;  // files and lines already warned about
    int transmission_materials_ = 0;
    int clamped_count_ = 0;
    std::string clamped_;
};

}  // namespace
}  // namespace wavelux::mgf

namespace wavelux {

void LoadMgfInto(const std::string& path, Scene& scene, const MgfOptions& options) {
    mgf::Loader loader(scene, options);
    loader.root_ = path;
    loader.LoadFile(path, {});
    loader.Finish();
}

}  // namespace wavelux
