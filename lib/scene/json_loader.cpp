// The JSON scene format (README "Scene format"). Every key is checked: unknown keys are errors
// naming their JSON path, because they are almost always typos.

#include <fmt/format.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "scene/loader.h"

namespace wavelux {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

class JsonReader {
  public:
    explicit JsonReader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void Fail(const std::string& path, const std::string& what) const {
        throw SceneError({file_, 0, path.empty() ? "/" : path}, what);
    }

    void CheckKeys(const json& j, const std::string& path,
                   std::initializer_list<const char*> allowed) const {
        if (!j.is_object()) Fail(path, "expected an object");
        const std::set<std::string> ok(allowed.begin(), allowed.end());
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (!ok.count(it.key())) {
                std::string list;
                for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
                Fail(path + "/" + it.key(),
                     fmt::format("unknown key '{}' (expected one of: {})", it.key(), list));
            }
        }
    }

    double Number(const json& j, const std::string& path) const {
        if (!j.is_number()) Fail(path, "expected a number");
        const double v = j.get<double>();
        if (!std::isfinite(v)) Fail(path, "expected a finite number");
        return v;
    }

    Vec3 Vector(const json& j, const std::string& path) const {
        if (!j.is_array() || j.size() != 3) Fail(path, "expected an array of 3 numbers");
        return {Number(j[0], path + "/0"), Number(j[1], path + "/1"), Number(j[2], path + "/2")};
    }

    Rgb Color(const json& j, const std::string& path) const {
        if (j.is_number()) {
            const float v = float(Number(j, path));
            return Rgb(v);
        }
        const Vec3 v = Vector(j, path);
        return {float(v.x), float(v.y), float(v.z)};
    }

    bool Bool(const json& j, const std::string& path) const {
        if (!j.is_boolean()) Fail(path, "expected true or false");
        return j.get<bool>();
    }

    std::string String(const json& j, const std::string& path) const {
        if (!j.is_string()) Fail(path, "expected a string");
        return j.get<std::string>();
    }

    const std::string& file() const { return file_; }

  private:
    std::string file_;
};

void ParseMaterial(const JsonReader& r, const json& j, const std::string& path, Material& m) {
    r.CheckKeys(j, path,
                {"diffuse", "emission", "two_sided", "phong", "ward", "ggx", "constant_albedo"});
    if (j.contains("diffuse")) m.diffuse = r.Color(j["diffuse"], path + "/diffuse");
    if (j.contains("emission")) m.emission = r.Color(j["emission"], path + "/emission");
    if (j.contains("two_sided")) m.two_sided = r.Bool(j["two_sided"], path + "/two_sided");
    // One lobe per material: the lobe given here replaces an included material's.
    int lobes = 0;
    for (const char* key : {"phong", "ward", "ggx", "constant_albedo"}) lobes += j.contains(key);
    if (lobes > 1)
        r.Fail(path, "at most one glossy lobe (phong, ward, ggx or constant_albedo) per material");
    if (j.contains("phong")) {
        const std::string p = path + "/phong";
        r.CheckKeys(j["phong"], p, {"specular", "exponent"});
        PhongLobe lobe;
        if (j["phong"].contains("specular"))
            lobe.specular = r.Color(j["phong"]["specular"], p + "/specular");
        if (j["phong"].contains("exponent"))
            lobe.exponent = float(r.Number(j["phong"]["exponent"], p + "/exponent"));
        m.ClearLobes();
        m.phong = lobe;
    }
    if (j.contains("ward")) {
        const std::string p = path + "/ward";
        const json& w = j["ward"];
        r.CheckKeys(w, p, {"specular", "alpha_x", "alpha_y", "alpha", "tangent"});
        WardLobe lobe;
        if (w.contains("specular")) lobe.specular = r.Color(w["specular"], p + "/specular");
        if (w.contains("alpha"))
            lobe.alpha_x = lobe.alpha_y = float(r.Number(w["alpha"], p + "/alpha"));
        if (w.contains("alpha_x")) lobe.alpha_x = float(r.Number(w["alpha_x"], p + "/alpha_x"));
        if (w.contains("alpha_y")) lobe.alpha_y = float(r.Number(w["alpha_y"], p + "/alpha_y"));
        if (w.contains("tangent")) lobe.tangent = Normalize(r.Vector(w["tangent"], p + "/tangent"));
        m.ClearLobes();
        m.ward = lobe;
    }
    if (j.contains("ggx")) {
        const std::string p = path + "/ggx";
        const json& g = j["ggx"];
        r.CheckKeys(g, p, {"reflectance", "roughness"});
        GgxLobe lobe;
        if (g.contains("reflectance"))
            lobe.reflectance = r.Color(g["reflectance"], p + "/reflectance");
        if (g.contains("roughness"))
            lobe.roughness = float(r.Number(g["roughness"], p + "/roughness"));
        m.ClearLobes();
        m.ggx = lobe;
    }
    if (j.contains("constant_albedo")) {
        const std::string p = path + "/constant_albedo";
        const json& c = j["constant_albedo"];
        r.CheckKeys(c, p, {"reflectance"});
        ConstantAlbedoLobe lobe;
        if (c.contains("reflectance"))
            lobe.reflectance = r.Color(c["reflectance"], p + "/reflectance");
        m.ClearLobes();
        m.constant_albedo = lobe;
    }
    m.origin = {r.file(), 0, path};
    try {
        ValidateMaterial(m);
    } catch (const SceneError& e) {
        r.Fail(path, e.detail());
    }
}

bool WildcardMatch(const std::string& pattern, const std::string& text) {
    // Iterative '*' matching (no other metacharacters).
    std::size_t p = 0, t = 0, star = std::string::npos, mark = 0;
    while (t < text.size()) {
        if (p < pattern.size() && pattern[p] == text[t]) {
            ++p;
            ++t;
        } else if (p < pattern.size() && pattern[p] == '*') {
            star = p++;
            mark = t;
        } else if (star != std::string::npos) {
            p = star + 1;
            t = ++mark;
        } else {
            return false;
        }
    }
    while (p < pattern.size() && pattern[p] == '*') ++p;
    return p == pattern.size();
}

json ParseFile(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw SceneError({path, 0, {}}, "cannot open file");
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    auto line_of = [&](std::size_t byte) {
        const std::size_t upto = std::min<std::size_t>(byte, text.size());
        return 1 + int(std::count(text.begin(), text.begin() + long(upto), '\n'));
    };
    try {
        return json::parse(text);
    } catch (const json::parse_error& e) {
        std::string msg = e.what();
        const auto pos = msg.find("syntax error");
        throw SceneError({path, line_of(e.byte), {}},
                         pos == std::string::npos ? msg : msg.substr(pos));
    } catch (const json::out_of_range& e) {
        // A number past the range of a double ("number overflow parsing '1e400'"): located at
        // the first occurrence of its text.
        const std::string msg = e.what();
        const auto open = msg.find('\''), close = msg.rfind('\'');
        const std::string number =
            open != std::string::npos && close > open ? msg.substr(open + 1, close - open - 1) : "";
        const std::size_t at = number.empty() ? std::string::npos : text.find(number);
        throw SceneError({path, at == std::string::npos ? 0 : line_of(at), {}},
                         "number out of the range of a double" +
                             (number.empty() ? std::string() : ": " + number));
    } catch (const json::exception& e) {
        throw SceneError({path, 0, {}}, std::string("invalid JSON: ") + e.what());
    }
}

// Flatland scene (README "Flatland scenes"): { "flatland": true, "materials": {...},
// "segments": [ {"from": [x, y], "to": [x, y], "material": "name", "name": "..."}, ... ],
// "solver": {...} }. A segment from → to faces the side its direction rotated by +90° points
// to (to the left when walking from → to).
void ParseSegments(const JsonReader& r, const json& root, Scene& scene) {
    const std::string& path = r.file();
    if (!root.contains("segments")) r.Fail("", "a flatland scene needs 'segments'");
    const json& segs = root["segments"];
    if (!segs.is_array() || segs.empty()) r.Fail("/segments", "expected a non-empty array");
    auto point = [&](const json& j, const std::string& p) {
        if (!j.is_array() || j.size() != 2) r.Fail(p, "expected an array of 2 numbers [x, y]");
        return Vec2{r.Number(j[0], p + "/0"), r.Number(j[1], p + "/1")};
    };
    for (std::size_t i = 0; i < segs.size(); ++i) {
        const std::string p = "/segments/" + std::to_string(i);
        const json& s = segs[i];
        r.CheckKeys(s, p, {"name", "from", "to", "material"});
        const std::string name =
            s.contains("name") ? r.String(s["name"], p + "/name") : fmt::format("segment{}", i);
        for (const char* k : {"from", "to", "material"})
            if (!s.contains(k)) r.Fail(p, fmt::format("missing key '{}'", k));
        const std::string mname = r.String(s["material"], p + "/material");
        const std::int64_t mi = scene.FindMaterial(mname);
        if (mi < 0) r.Fail(p + "/material", fmt::format("unknown material '{}'", mname));
        const Vec2 a = point(s["from"], p + "/from"), b = point(s["to"], p + "/to");
        scene.AddSegment(a, b, std::uint32_t(mi), name, {path, 0, p});
    }
}

}  // namespace

Scene LoadJsonScene(const std::string& path, const SceneLimits& limits) {
    const json root = ParseFile(path);
    const JsonReader r(path);
    r.CheckKeys(
        root, "",
        {"include", "materials", "assign", "surfaces", "camera", "solver", "flatland", "segments"});
    Scene scene;
    scene.source = path;
    scene.max_surfaces = limits.max_surfaces;
    const fs::path dir = fs::path(path).parent_path();
    const bool flatland = root.contains("flatland") && r.Bool(root["flatland"], "/flatland");
    if (!flatland && root.contains("segments"))
        r.Fail("/segments", "segments need \"flatland\": true");
    if (flatland) {
        for (const char* k : {"include", "assign", "surfaces", "camera"})
            if (root.contains(k))
                r.Fail(std::string("/") + k,
                       fmt::format("'{}' is not allowed in a flatland scene", k));
    }

    if (root.contains("include")) {
        const json& inc = root["include"];
        if (!inc.is_array()) r.Fail("/include", "expected an array of file names");
        for (std::size_t i = 0; i < inc.size(); ++i) {
            const std::string p = "/include/" + std::to_string(i);
            const fs::path file = dir / r.String(inc[i], p);
            const std::string ext = file.extension().string();
            if (!fs::exists(file))
                r.Fail(p, fmt::format("included file '{}' does not exist", file.string()));
            if (ext == ".obj" || ext == ".OBJ") {
                LoadObjInto(file.string(), scene);
            } else if (ext == ".mgf" || ext == ".MGF") {
                LoadMgfInto(file.string(), scene);
            } else if (ext == ".gltf" || ext == ".GLTF" || ext == ".glb" || ext == ".GLB") {
                LoadGltfInto(file.string(), scene);
            } else {
                r.Fail(p, fmt::format("cannot include '{}': supported formats are .obj, .mgf, "
                                      ".gltf and .glb",
                                      file.string()));
            }
        }
    }
    if (root.contains("materials")) {
        const json& mats = root["materials"];
        if (!mats.is_object()) r.Fail("/materials", "expected an object of named materials");
        for (auto it = mats.begin(); it != mats.end(); ++it) {
            const std::string p = "/materials/" + it.key();
            Material m;
            const std::int64_t existing = scene.FindMaterial(it.key());
            if (existing >= 0) m = scene.materials[std::size_t(existing)];  // override in place
            m.name = it.key();
            ParseMaterial(r, it.value(), p, m);
            scene.AddMaterial(std::move(m));
        }
    }
    if (flatland) ParseSegments(r, root, scene);
    if (root.contains("surfaces")) {
        const json& surfs = root["surfaces"];
        if (!surfs.is_array()) r.Fail("/surfaces", "expected an array");
        for (std::size_t i = 0; i < surfs.size(); ++i) {
            const std::string p = "/surfaces/" + std::to_string(i);
            const json& s = surfs[i];
            r.CheckKeys(s, p, {"name", "quad", "triangle", "polygon", "material"});
            const std::string name =
                s.contains("name") ? r.String(s["name"], p + "/name") : fmt::format("surface{}", i);
            if (!s.contains("material")) r.Fail(p, "missing key 'material'");
            const std::string mname = r.String(s["material"], p + "/material");
            const std::int64_t mi = scene.FindMaterial(mname);
            if (mi < 0) r.Fail(p + "/material", fmt::format("unknown material '{}'", mname));
            int kinds =
                int(s.contains("quad")) + int(s.contains("triangle")) + int(s.contains("polygon"));
            if (kinds != 1) r.Fail(p, "give exactly one of 'quad', 'triangle' or 'polygon'");
            const char* key =
                s.contains("quad") ? "quad" : (s.contains("triangle") ? "triangle" : "polygon");
            const json& verts = s[key];
            const std::size_t want =
                std::string(key) == "quad" ? 4 : (std::string(key) == "triangle" ? 3 : 0);
            if (!verts.is_array() || (want && verts.size() != want) || verts.size() < 3) {
                r.Fail(p + "/" + key, want ? fmt::format("expected {} vertices", want)
                                           : "expected at least 3 vertices");
            }
            std::vector<Vec3> vs;
            for (std::size_t k = 0; k < verts.size(); ++k)
                vs.push_back(r.Vector(verts[k], fmt::format("{}/{}/{}", p, key, k)));
            scene.AddPolygon(vs, std::uint32_t(mi), name, {path, 0, p});
        }
    }
    if (root.contains("assign")) {
        const json& assign = root["assign"];
        if (!assign.is_object()) r.Fail("/assign", "expected an object of pattern: material");
        for (auto it = assign.begin(); it != assign.end(); ++it) {
            const std::string p = "/assign/" + it.key();
            const std::string mname = r.String(it.value(), p);
            const std::int64_t mi = scene.FindMaterial(mname);
            if (mi < 0) r.Fail(p, fmt::format("unknown material '{}'", mname));
            std::size_t matched = 0;
            for (Surface& s : scene.surfaces) {
                if (WildcardMatch(it.key(), s.name)) {
                    s.material = std::uint32_t(mi);
                    ++matched;
                }
            }
            if (matched == 0)
                scene.warnings.push_back(
                    fmt::format("{}: {}: pattern matches no surface", path, p));
        }
    }
    if (root.contains("camera")) {
        const json& c = root["camera"];
        r.CheckKeys(c, "/camera", {"eye", "target", "up", "fov_deg", "width", "height"});
        Camera cam;
        if (c.contains("eye")) cam.eye = r.Vector(c["eye"], "/camera/eye");
        if (c.contains("target")) cam.target = r.Vector(c["target"], "/camera/target");
        if (c.contains("up")) cam.up = r.Vector(c["up"], "/camera/up");
        if (c.contains("fov_deg")) cam.fov_deg = r.Number(c["fov_deg"], "/camera/fov_deg");
        if (c.contains("width")) cam.width = int(r.Number(c["width"], "/camera/width"));
        if (c.contains("height")) cam.height = int(r.Number(c["height"], "/camera/height"));
        if (!(cam.fov_deg > 0 && cam.fov_deg < 180))
            r.Fail("/camera/fov_deg", "must be in (0, 180)");
        if (cam.width < 1 || cam.height < 1 || cam.width > 16384 || cam.height > 16384)
            r.Fail("/camera", "width and height must be in 1..16384");
        if (Length(cam.target - cam.eye) <= 0) r.Fail("/camera", "eye and target coincide");
        if (Length(Cross(cam.target - cam.eye, cam.up)) <= 0)
            r.Fail("/camera/up", "up is parallel to the view direction");
        scene.camera = cam;
        scene.has_camera = true;
    }
    if (root.contains("solver")) {
        if (!root["solver"].is_object()) r.Fail("/solver", "expected an object");
        for (auto it = root["solver"].begin(); it != root["solver"].end(); ++it) {
            const json& v = it.value();
            SceneSetting e;
            e.key = it.key();
            if (v.is_number_unsigned()) {
                e.kind = SceneSetting::Kind::Number;
                e.value = std::to_string(v.get<std::uint64_t>());
            } else if (v.is_number_integer()) {
                e.kind = SceneSetting::Kind::Number;
                e.value = std::to_string(v.get<std::int64_t>());
            } else if (v.is_number()) {
                e.kind = SceneSetting::Kind::Number;
                e.value = fmt::format("{}", v.get<double>());
            } else if (v.is_string()) {
                e.kind = SceneSetting::Kind::String;
                e.value = v.get<std::string>();
            } else if (v.is_boolean()) {
                e.kind = SceneSetting::Kind::Boolean;
                e.value = v.get<bool>() ? "true" : "false";
            }
            scene.solver_settings.push_back(std::move(e));
        }
    }
    scene.Finalize();
    if (!scene.has_camera && !scene.flatland) scene.camera = FramingCamera(scene);
    return scene;
}

}  // namespace wavelux
