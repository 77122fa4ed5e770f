#include "radiance/glossy_transport.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "bsdf/hemisphere_map.h"
#include "oracle/importance_oracle.h"
#include "scene/scene.h"
#include "solver/system.h"
#include "util/check.h"
#include "util/error.h"
#include "util/log.h"

namespace wavelux {
namespace {

constexpr double kPi = std::numbers::pi;

int Bins(int resolution) {
    return resolution * resolution;
}

// Centre direction (local frame) of bin `b` of an n × n grid, jittered to sub-cell (sx, sy) of
// a `sub` × `sub` stratification.
Vec3 BinDirection(int b, int n, int sx = 0, int sy = 0, int sub = 1) {
    const int i = b % n, j = b / n;
    const double u = (i + (sx + 0.5) / sub) / n, v = (j + (sy + 0.5) / sub) / n;
    return UnitSquareToHemisphere({u, v});
}

// Solid angle and projected solid angle of each bin of an n × n grid, by the map's Jacobian on
// an 8 × 8 midpoint rule per bin.
void BinMeasures(int n, std::vector<float>& solid_angle, std::vector<float>& projected) {
    const int bins = Bins(n);
    solid_angle.assign(std::size_t(bins), 0.0f);
    projected.assign(std::size_t(bins), 0.0f);
    constexpr int kRule = 8;
    for (int b = 0; b < bins; ++b) {
        double omega = 0, cosine = 0;
        for (int sy = 0; sy < kRule; ++sy) {
            for (int sx = 0; sx < kRule; ++sx) {
                const Vec2 uv{(b % n + (sx + 0.5) / kRule) / n, (b / n + (sy + 0.5) / kRule) / n};
                const double dw =
                    UnitSquareToHemisphereJacobian(uv) / (double(n) * n) / (kRule * kRule);
                omega += dw;
                cosine += dw * UnitSquareToHemisphere(uv).z;
            }
        }
        solid_angle[std::size_t(b)] = float(omega);
        projected[std::size_t(b)] = float(cosine);
    }
}

// Bilinear weights of the four incoming-bin centres around local direction `local` (rows of the
// BRDF table); false below the horizon.
bool IncomingRows(const Vec3& local, int n, int rows[4], float weights[4]) {
    if (!(local.z > 0)) return false;
    const Vec2 uv = HemisphereToUnitSquare(local);
    const double x = std::clamp(uv.x * n - 0.5, 0.0, n - 1.0);
    const double y = std::clamp(uv.y * n - 0.5, 0.0, n - 1.0);
    const int i0 = std::min(int(x), n - 1), j0 = std::min(int(y), n - 1);
    const int i1 = std::min(i0 + 1, n - 1), j1 = std::min(j0 + 1, n - 1);
    const float tx = float(x - i0), ty = float(y - j0);
    rows[0] = j0 * n + i0;
    rows[1] = j0 * n + i1;
    rows[2] = j1 * n + i0;
    rows[3] = j1 * n + i1;
    weights[0] = (1 - tx) * (1 - ty);
    weights[1] = tx * (1 - ty);
    weights[2] = (1 - tx) * ty;
    weights[3] = tx * ty;
    return true;
}

// Adds irradiance arriving from world direction `toward_source` to a receiver's incoming
// bins, bilinear between the bin centres of the BRDF table's rows (Pull() applies the table
// once per receiver, not once per link).
template <typename Surface>
void BinIncoming(const Surface& sd, float* in, const Vec3& toward_source, const Rgb& irradiance) {
    int rows[4];
    float w[4];
    if (!IncomingRows(sd.frame.ToLocal(toward_source), sd.resolution, rows, w)) return;
    for (int q = 0; q < 4; ++q)
        for (int c = 0; c < 3; ++c)
            in[std::size_t(rows[q]) * 3 + std::size_t(c)] += w[q] * irradiance[c];
}

// Morton code of bin (i, j) of an n × n grid, n ≤ 64: the bits of i and j interleaved, i first,
// so that each quadtree cell is a contiguous range of codes.
std::uint16_t Morton(int i, int j) {
    std::uint32_t code = 0;
    for (int bit = 0; bit < 6; ++bit)
        code |= ((std::uint32_t(i) >> bit & 1u) << (2 * bit)) |
                ((std::uint32_t(j) >> bit & 1u) << (2 * bit + 1));
    return std::uint16_t(code);
}

int LocalBin(const Vec3& local, int n) {
    if (!(local.z > 0)) return -1;
    const Vec2 uv = HemisphereToUnitSquare(local);
    const int i = std::clamp(int(uv.x * n), 0, n - 1), j = std::clamp(int(uv.y * n), 0, n - 1);
    return j * n + i;
}

class GlossyOracle final : public Oracle {
  public:
    GlossyOracle(std::unique_ptr<Oracle> base, const GlossyTransport& transport, ErrorNorm norm)
        : base_(std::move(base)), transport_(transport), norm_(norm) {}
    std::string_view name() const override { return "glossy"; }

    OracleEstimate Estimate(const RadiositySystem& system, NodeId r, NodeId s) const override {
        OracleEstimate est = base_->Estimate(system, r, s);
        const Hierarchy& h = system.hierarchy();
        if (!transport_.ClaimsElementLink(system, r, s)) return est;
        const std::uint32_t sr = h.Surface(r), ss = h.Surface(s);
        const Polygon rp = h.shape(r).ToPolygon(), sp = h.shape(s).ToPolygon();
        const double d2 = std::max(1e-30, LengthSquared(rp.Centroid() - sp.Centroid()));
        const double ar = h.node(r).area, as = h.node(s).area;
        const double spread = (std::sqrt(ar) + std::sqrt(as)) / std::sqrt(d2);
        const double ff = std::min(1.0, as / (kPi * d2));
        const double bs = system.solution().Average(s).Max();
        const double ls = kPi * transport_.MaxRadiance(s);  // as a radiosity
        double error = 0;
        if (transport_.IsGlossy(sr))
            error += transport_.PeakReflectance(sr) * (bs + ls) * ff *
                     std::min(1.0, spread / transport_.LobeWidth(sr));
        if (transport_.IsGlossy(ss))
            error += system.Reflectance(sr).Max() * ls * ff *
                     std::min(1.0, spread / transport_.LobeWidth(ss));
        const double normalized = NormalizeError(system, r, error, norm_);
        if (normalized > est.error) {
            est.error = normalized;
            est.preferred = ar >= as ? SplitEnd::Receiver : SplitEnd::Source;
        }
        return est;
    }
    double PartiallyVisibleError(const RadiositySystem& system, NodeId r, NodeId s,
                                 const OracleEstimate& estimate, double visibility) const override {
        return base_->PartiallyVisibleError(system, r, s, estimate, visibility);
    }

  private:
    std::unique_ptr<Oracle> base_;
    const GlossyTransport& transport_;
    ErrorNorm norm_;
};

}  // namespace

GlossyTransport::GlossyTransport(const RadiositySystem& system, const GlossySettings& settings) {
    sphere_n_ = settings.cluster_resolution;
    adaptive_ = settings.adaptive;
    start_resolution_ = settings.start_resolution;
    const Scene& scene = system.scene();
    surfaces_.resize(scene.surfaces.size());
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
        const Surface& surf = scene.surfaces[i];
        const Material& m = scene.materials[surf.material];
        SurfaceData& sd = surfaces_[i];
        sd.brdf = Brdf::FromMaterial(m);
        sd.frame = ShadingFrame(surf.normal, m);
        if (sd.brdf.IsDiffuse()) continue;
        const double lobe_width = sd.lobe_width = sd.brdf.LobeWidth();
        // A bin spans about π/n of polar angle; aim for half the lobe width.
        int n = settings.min_resolution;
        while (n < settings.max_resolution && kPi / n > 0.5 * lobe_width) n *= 2;
        sd.resolution = n;
        const Rgb peak = sd.brdf.EvaluateGlossy({0, 0, 1}, {0, 0, 1});
        sd.peak = kPi * peak.Max();
    }
    // One table per glossy material, in the local frame, shared by its surfaces.
    std::vector<std::uint32_t> first_of_material(scene.materials.size(), 0xffffffffu);
    std::vector<std::uint32_t> owners;  // a surface per table, for its BRDF and resolution
    for (std::uint32_t i = 0; i < surfaces_.size(); ++i) {
        if (surfaces_[i].resolution == 0) continue;
        std::uint32_t& first = first_of_material[scene.surfaces[i].material];
        if (first == 0xffffffffu) {
            first = std::uint32_t(tables_.size());
            tables_.push_back(std::make_unique<BrdfTable>());
            owners.push_back(i);
        }
        surfaces_[i].table = tables_[first].get();
    }
    // Tabulate f_g(incoming direction at a bin centre, outgoing bin), averaged over 2 × 2
    // stratified directions of the outgoing bin (its Haar projection).
    tbb::parallel_for(std::size_t(0), tables_.size(), [&](std::size_t t) {
        const SurfaceData& owner = surfaces_[owners[t]];
        BrdfTable& sd = *tables_[t];
        const Brdf& brdf = owner.brdf;
        const int n = owner.resolution, bins = Bins(n);
        BinMeasures(n, sd.solid_angle, sd.projected);
        sd.morton.resize(std::size_t(bins));
        sd.bin_of_morton.resize(std::size_t(bins));
        for (int b = 0; b < bins; ++b) {
            sd.morton[std::size_t(b)] = Morton(b % n, b / n);
            sd.bin_of_morton[sd.morton[std::size_t(b)]] = std::uint16_t(b);
        }
        // Rows are stored sparsely: a lobe covers few outgoing bins, so each row keeps its
        // largest entries and drops the smallest ones whose reflected power (f · projected
        // solid angle) adds up to at most kDroppedPower of the row's, but never an entry above
        // kDroppedValue of the row's largest f. Power alone would drop whole bins of a broad
        // lobe next to the horizon, where the projected solid angle is small but the radiance
        // is not (a white furnace lost 30% of its glossy radiance toward the 16 × 16 grid's
        // grazing corner bins); the value bound keeps every dropped radiance below 1% of the
        // lobe's peak.
        constexpr int kSub = 2;
        constexpr double kDroppedPower = 1e-3, kDroppedValue = 1e-2;
        std::vector<Rgb> row(static_cast<std::size_t>(bins));
        std::vector<std::pair<double, int>> order(static_cast<std::size_t>(bins));
        std::vector<char> keep(static_cast<std::size_t>(bins));
        sd.row_offset.assign(1, 0);
        for (int in = 0; in < bins; ++in) {
            const Vec3 wi = BinDirection(in, n);
            double total = 0, largest = 0;
            for (int out = 0; out < bins; ++out) {
                Rgb f;
                for (int sy = 0; sy < kSub; ++sy)
                    for (int sx = 0; sx < kSub; ++sx)
                        f += brdf.EvaluateGlossy(wi, BinDirection(out, n, sx, sy, kSub));
                f = f / float(kSub * kSub);
                row[std::size_t(out)] = f;
                largest = std::max(largest, double(f.Max()));
                const double power = f.Max() * sd.projected[std::size_t(out)];
                order[std::size_t(out)] = {power, out};
                total += power;
            }
            std::sort(order.begin(), order.end());
            std::fill(keep.begin(), keep.end(), 1);
            double dropped = 0;
            for (const auto& [power, out] : order) {
                if (dropped + power > kDroppedPower * total) break;
                if (row[std::size_t(out)].Max() > kDroppedValue * largest) continue;
                dropped += power;
                keep[std::size_t(out)] = 0;
            }
            for (int out = 0; out < bins; ++out) {
                if (!keep[std::size_t(out)]) continue;
                sd.column.push_back(std::uint32_t(out));
                for (int c = 0; c < 3; ++c) sd.value.push_back(row[std::size_t(out)][c]);
            }
            sd.row_offset.push_back(std::uint32_t(sd.column.size()));
        }
    });
}

GlossyTransport& GlossyTransport::Attach(RadiositySystem& system, const GlossySettings& settings) {
    if (system.basis().size() != 1)
        throw SettingsError("glossy radiance needs the haar basis (got " +
                            std::string(system.basis().name()) + ")");
    if (system.scene().flatland) throw SettingsError("glossy radiance needs a 3D scene");
    const Hierarchy& h = system.hierarchy();
    for (NodeId n = NodeId(h.surface_count()); n < h.size(); ++n)
        if (h.IsElement(n))
            throw SettingsError("glossy radiance must be attached before any subdivision");
    auto pow2 = [](int v) { return v > 0 && (v & (v - 1)) == 0; };
    if (!pow2(settings.min_resolution) || !pow2(settings.max_resolution) ||
        settings.min_resolution > settings.max_resolution || settings.max_resolution > 64)
        throw SettingsError("glossy resolutions must be powers of two with min ≤ max ≤ 64");
    if (!pow2(settings.cluster_resolution) || settings.cluster_resolution > 64)
        throw SettingsError("the glossy cluster resolution must be a power of two ≤ 64");
    if (!pow2(settings.start_resolution) || settings.start_resolution > 64)
        throw SettingsError("the glossy start resolution must be a power of two ≤ 64");
    std::unique_ptr<GlossyTransport> t(new GlossyTransport(system, settings));
    bool any = false;
    for (const SurfaceData& sd : t->surfaces_) any = any || sd.resolution > 0;
    if (!any) throw SettingsError("glossy radiance: the scene has no glossy surface");
    GlossyTransport& ref = *t;
    system.AttachExtension(std::move(t));
    return ref;
}

bool GlossyTransport::ClaimsElementLink(const RadiositySystem& system, NodeId receiver,
                                        NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    return h.IsElement(receiver) && h.IsElement(source) &&
           (IsGlossy(h.Surface(receiver)) || IsGlossy(h.Surface(source)));
}

std::unique_ptr<Oracle> GlossyTransport::WrapOracle(std::unique_ptr<Oracle> element_oracle,
                                                    ErrorNorm norm) const {
    return std::make_unique<GlossyOracle>(std::move(element_oracle), *this, norm);
}

int GlossyTransport::Bin(std::uint32_t surface, const Vec3& direction) const {
    const SurfaceData& sd = surfaces_[surface];
    if (sd.resolution == 0) return -1;
    return LocalBin(sd.frame.ToLocal(direction), sd.resolution);
}

void GlossyTransport::Coupling(const RadiositySystem& system, NodeId receiver, NodeId source,
                               float visibility, std::span<float> record) const {
    (void)visibility;  // already in the Haar coupling record[0]
    const Hierarchy& h = system.hierarchy();
    const Vec3 d = Normalize(h.shape(source).ToPolygon().Centroid() -
                             h.shape(receiver).ToPolygon().Centroid());
    record[1] = float(d.x);
    record[2] = float(d.y);
    record[3] = float(d.z);
    // The source's Morton code toward the receiver (its cells may change between passes).
    const std::uint32_t ss = h.Surface(source);
    const int bin = Bin(ss, -d);
    record[4] = bin < 0 ? -1.0f : float(surfaces_[ss].table->morton[std::size_t(bin)]);
}

std::size_t GlossyTransport::CellCount(NodeId node) const {
    return node < slot_.size() && slot_[node] != kNoSlot ? cell_count_[slot_[node]] : 0;
}

int GlossyTransport::CellBins(const RadiositySystem& system, NodeId node,
                              const Vec3& direction) const {
    const std::uint32_t surface = system.hierarchy().Surface(node);
    const int bin = Bin(surface, direction);
    if (bin < 0 || node >= slot_.size() || slot_[node] == kNoSlot) return 0;
    const std::uint32_t slot = slot_[node];
    const std::uint32_t code = surfaces_[surface].table->morton[std::size_t(bin)];
    const std::uint32_t cell = CellIndex(slot, code), count = cell_count_[slot];
    const std::uint16_t* starts = cell_start_.data() + cell_first_[slot];
    return int((cell + 1 < count ? starts[cell + 1] : slot_bins_[slot]) - starts[cell]);
}

Rgb GlossyTransport::CellRadiance(const RadiositySystem& system, NodeId node,
                                  const Vec3& direction) const {
    const std::uint32_t surface = system.hierarchy().Surface(node);
    const int bin = Bin(surface, direction);
    if (bin < 0 || node >= slot_.size() || slot_[node] == kNoSlot) return {};
    const float* L = RadianceAt(slot_[node], surfaces_[surface].table->morton[std::size_t(bin)]);
    return {L[0], L[1], L[2]};
}

void GlossyTransport::IndexBlocks(std::uint32_t slot) {
    const std::uint32_t bins = slot_bins_[slot], blocks = std::min(kBlocks, bins);
    const std::uint32_t size = bins / blocks, count = cell_count_[slot];
    const std::uint16_t* starts = cell_start_.data() + cell_first_[slot];
    std::uint16_t* index = block_cell_.data() + std::size_t(slot) * kBlocks;
    for (std::uint32_t b = 0, cell = 0; b < blocks; ++b) {
        while (cell + 1 < count && starts[cell + 1] <= b * size) ++cell;
        index[b] = std::uint16_t(cell);
    }
}

std::uint32_t GlossyTransport::CellIndex(std::uint32_t slot, std::uint32_t code) const {
    const std::uint32_t bins = slot_bins_[slot], count = cell_count_[slot];
    if (count == bins) return code;  // the full grid
    const std::uint32_t blocks = std::min(kBlocks, bins), size = bins / blocks;
    const std::uint32_t b = code / size;
    const std::uint16_t* index = block_cell_.data() + std::size_t(slot) * kBlocks;
    const std::uint32_t lo = index[b], hi = b + 1 < blocks ? index[b + 1] + 1u : count;
    if (hi - lo == 1) return lo;
    const std::uint16_t* starts = cell_start_.data() + cell_first_[slot];
    return std::uint32_t(std::upper_bound(starts + lo, starts + std::min(hi, count), code) -
                         starts) -
           1;
}

const float* GlossyTransport::RadianceAt(std::uint32_t slot, std::uint32_t morton) const {
    return radiance_.data() + (std::size_t(cell_first_[slot]) + CellIndex(slot, morton)) * 3;
}

void GlossyTransport::Expand(std::uint32_t slot, const BrdfTable& table,
                             std::vector<float>& fine) const {
    const std::size_t bins = table.morton.size();
    fine.resize(bins * 3);
    const std::size_t first = cell_first_[slot], count = cell_count_[slot];
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t end = k + 1 < count ? cell_start_[first + k + 1] : bins;
        const float* v = radiance_.data() + (first + k) * 3;
        for (std::size_t m = cell_start_[first + k]; m < end; ++m)
            std::copy(v, v + 3, fine.data() + std::size_t(table.bin_of_morton[m]) * 3);
    }
}

void GlossyTransport::CellMean(const BrdfTable& table, const float* fine, std::size_t begin,
                               std::size_t end, double mean[3]) {
    double weight = 0;
    mean[0] = mean[1] = mean[2] = 0;
    for (std::size_t m = begin; m < end; ++m) {
        const std::size_t b = table.bin_of_morton[m];
        const double w = table.projected[b];
        weight += w;
        for (int c = 0; c < 3; ++c) mean[c] += w * fine[b * 3 + std::size_t(c)];
    }
    for (int c = 0; c < 3; ++c) mean[c] = weight > 0 ? mean[c] / weight : 0;
}

void GlossyTransport::Restrict(const BrdfTable& table, const float* fine,
                               std::span<const std::uint16_t> starts, float* out) {
    const std::size_t bins = table.morton.size();
    for (std::size_t k = 0; k < starts.size(); ++k) {
        double mean[3];
        CellMean(table, fine, starts[k], k + 1 < starts.size() ? starts[k + 1] : bins, mean);
        for (int c = 0; c < 3; ++c) out[k * 3 + std::size_t(c)] = float(mean[c]);
    }
}

void GlossyTransport::SyncSlots(const RadiositySystem& system) {
    const Hierarchy& h = system.hierarchy();
    const std::size_t old = slot_.size();
    if (old >= h.size()) return;
    slot_.resize(h.size(), kNoSlot);
    std::vector<std::uint16_t> starts;
    std::vector<float> values, fine;
    // With clusters, surface roots keep the full grid: their radiance feeds the clusters'
    // intensity tables, and a root's area-averaged radiance is smooth enough to stay coarse
    // where its elements are not.
    const bool full_roots = system.NodeExtension() != nullptr;
    auto start_grid = [&](int n, std::size_t bins) {
        const std::size_t cells = std::size_t(Bins(n)), size = bins / cells;
        starts.resize(cells);
        for (std::size_t k = 0; k < cells; ++k) starts[k] = std::uint16_t(k * size);
    };
    for (NodeId node = NodeId(old); node < h.size(); ++node) {
        if (!h.IsElement(node)) continue;
        const SurfaceData& sd = surfaces_[h.Surface(node)];
        if (sd.resolution == 0) continue;
        const std::size_t bins = std::size_t(Bins(sd.resolution));
        slot_[node] = std::uint32_t(offset_.size());
        offset_.push_back(gathered_.size());
        gathered_.resize(gathered_.size() + bins * 3, 0.0f);
        slot_node_.push_back(node);
        // A new element starts from its parent's cells and radiance (pushed down unchanged),
        // from the start grid below a full-grid root; a surface root from the start grid,
        // dark.
        const int start = adaptive_ ? std::min(start_resolution_, sd.resolution) : sd.resolution;
        const NodeId parent = h.node(node).parent;
        if (parent != kNoNode && slot_[parent] != kNoSlot && full_roots &&
            parent < h.surface_count()) {
            Expand(slot_[parent], *sd.table, fine);
            start_grid(start, bins);
            values.resize(starts.size() * 3);
            Restrict(*sd.table, fine.data(), starts, values.data());
        } else if (parent != kNoNode && slot_[parent] != kNoSlot) {
            const std::uint32_t p = slot_[parent];
            const auto first = std::ptrdiff_t(cell_first_[p]),
                       count = std::ptrdiff_t(cell_count_[p]);
            starts.assign(cell_start_.begin() + first, cell_start_.begin() + first + count);
            values.assign(radiance_.begin() + first * 3, radiance_.begin() + (first + count) * 3);
        } else {
            start_grid(full_roots ? sd.resolution : start, bins);
            values.assign(starts.size() * 3, 0.0f);
        }
        cell_first_.push_back(std::uint32_t(cell_start_.size()));
        cell_count_.push_back(std::uint32_t(starts.size()));
        slot_bins_.push_back(std::uint16_t(bins));
        cell_start_.insert(cell_start_.end(), starts.begin(), starts.end());
        radiance_.insert(radiance_.end(), values.begin(), values.end());
        block_cell_.resize(slot_bins_.size() * kBlocks);
        IndexBlocks(std::uint32_t(slot_bins_.size() - 1));
    }
    incoming_.resize(gathered_.size(), 0.0f);
    max_.resize(offset_.size(), 0.0f);
    // New slots inherit their parent's bound with its radiance.
    for (std::size_t slot = 0; slot < slot_node_.size(); ++slot) {
        const NodeId parent = h.node(slot_node_[slot]).parent;
        if (slot_node_[slot] >= old && parent != kNoNode && slot_[parent] != kNoSlot)
            max_[slot] = max_[slot_[parent]];
    }
}

std::uint32_t GlossyTransport::SlotOf(const RadiositySystem& system, NodeId node) const {
    const Hierarchy& h = system.hierarchy();
    while (node != kNoNode) {
        if (node < slot_.size()) return slot_[node];
        node = h.node(node).parent;
    }
    return kNoSlot;
}

float GlossyTransport::MaxRadiance(NodeId node) const {
    if (node >= slot_.size() || slot_[node] == kNoSlot) return 0;
    return max_[slot_[node]];
}

void GlossyTransport::BeginGather(const RadiositySystem& system) {
    SyncSlots(system);
    std::fill(incoming_.begin(), incoming_.end(), 0.0f);
    gathering_ = true;
}

void GlossyTransport::Gather(const RadiositySystem& system, std::size_t link_index,
                             std::span<float> gathered) const {
    const LinkStore& store = system.links();
    const Link& l = store.links()[link_index];
    const std::span<const float> rec = store.Block(l, kRecordSize);
    const float k = rec[0];
    if (!(k > 0)) return;
    const Hierarchy& h = system.hierarchy();
    // Radiance the source sends toward the receiver, as a radiosity π L_s.
    Rgb sent = system.solution().Average(l.source);
    const int source_code = int(rec[4]);
    if (source_code >= 0) {
        const std::uint32_t slot = SlotOf(system, l.source);
        if (slot != kNoSlot) {
            const float* L = RadianceAt(slot, std::uint32_t(source_code));
            for (int c = 0; c < 3; ++c) sent[c] += float(kPi) * L[c];
        }
    }
    const Rgb irradiance = sent * k;
    for (int c = 0; c < 3; ++c) gathered[std::size_t(c)] += irradiance[c];

    const std::uint32_t surface = h.Surface(l.receiver);
    const SurfaceData& sd = surfaces_[surface];
    if (!gathering_ || sd.resolution == 0 || l.receiver >= slot_.size()) return;
    const std::uint32_t slot = slot_[l.receiver];
    if (slot == kNoSlot) return;
    BinIncoming(sd, incoming_.data() + offset_[slot], Vec3(rec[1], rec[2], rec[3]), irradiance);
}

void GlossyTransport::ReceiveDirectional(const RadiositySystem& system, NodeId element,
                                         const Vec3& toward_source, const Rgb& irradiance) const {
    if (!gathering_ || element >= slot_.size() || slot_[element] == kNoSlot) return;
    const SurfaceData& sd = surfaces_[system.hierarchy().Surface(element)];
    BinIncoming(sd, incoming_.data() + offset_[slot_[element]], toward_source, irradiance);
}

template <typename Visit>
void GlossyTransport::ForEachFineRadiance(const RadiositySystem& system, NodeId root,
                                          Visit&& visit) const {
    const Hierarchy& h = system.hierarchy();
    const std::size_t size = surfaces_[root].table->morton.size() * 3;
    const std::size_t levels = std::size_t(h.MaxLevel(root)) + 1;
    // Per tree level: what a node of level l passes to its children (row l + 1; row 0 is zero,
    // nothing above the root) and a node's full-grid radiance (row l).
    thread_local std::vector<float> pushed, pulled;
    pushed.assign((levels + 1) * size, 0.0f);
    pulled.resize(levels * size);
    auto recurse = [&](auto&& self, NodeId node) -> void {
        const std::uint32_t slot = slot_[node];
        const float* g = gathered_.data() + offset_[slot];
        const std::size_t level = h.node(node).level;
        const float* above = pushed.data() + level * size;
        float* total = pushed.data() + (level + 1) * size;
        for (std::size_t k = 0; k < size; ++k) total[k] = above[k] + g[k];
        float* fine = pulled.data() + level * size;
        const bool leaf = h.node(node).IsLeaf();
        if (leaf) {
            std::copy(total, total + size, fine);
        } else {
            const float area = h.node(node).area;
            std::fill(fine, fine + size, 0.0f);
            for (NodeId child : h.Children(node)) {
                self(self, child);
                const float w = area > 0 ? h.node(child).area / area : 0.25f;
                const float* lc = pulled.data() + (level + 1) * size;
                for (std::size_t k = 0; k < size; ++k) fine[k] += w * lc[k];
            }
        }
        visit(slot, node, static_cast<const float*>(fine), leaf);
    };
    recurse(recurse, root);
}

std::size_t GlossyTransport::RefineRepresentation(RadiositySystem& system, double eps,
                                                  ErrorNorm norm,
                                                  const ImportanceOracle* importance) {
    if (!adaptive_) return 0;
    // Slots are only appended, so a slot the importance solve knew lies inside its weights.
    const std::span<const float> directional =
        importance ? importance->directional() : std::span<const float>{};
    const Hierarchy& h = system.hierarchy();
    SyncSlots(system);
    std::vector<NodeId> roots;
    for (std::uint32_t s = 0; s < surfaces_.size(); ++s)
        if (surfaces_[s].resolution > 0) roots.push_back(NodeId(s));
    // New cells and their radiance per slot: every old cell, split into quarters wherever the
    // solution's truncation error in it, normalized and importance-weighted, exceeds ε.
    std::vector<std::vector<std::uint16_t>> starts(slot_node_.size());
    std::vector<std::vector<float>> values(slot_node_.size());
    tbb::parallel_for(std::size_t(0), roots.size(), [&](std::size_t i) {
        const BrdfTable& table = *surfaces_[roots[i]].table;
        const std::size_t bins = table.morton.size();
        ForEachFineRadiance(
            system, roots[i], [&](std::uint32_t slot, NodeId node, const float* fine, bool) {
                // NormalizeError() is linear in the error: the scale of a unit radiosity error.
                double scale = NormalizeError(system, node, 1.0, norm);
                // Importance by direction where the importance solve had this slot (or the
                // nearest ancestor's), else the node's.
                const float* by_bin = nullptr;
                if (!directional.empty()) {
                    std::uint32_t s = slot;
                    while (s != kNoSlot && offset_[s] / 3 + bins > directional.size()) {
                        const NodeId parent = h.node(slot_node_[s]).parent;
                        s = parent == kNoNode ? kNoSlot : slot_[parent];
                    }
                    if (s != kNoSlot) by_bin = directional.data() + offset_[s] / 3;
                }
                if (importance && !by_bin) scale *= importance->Weight(system, node);
                std::vector<std::uint16_t>& out = starts[slot];
                auto split = [&](auto&& self, std::size_t begin, std::size_t end) -> void {
                    if (end - begin > 1) {
                        double mean[3];
                        CellMean(table, fine, begin, end, mean);
                        // The largest radiance error of the cell's mean, as a radiosity (π L),
                        // and the largest importance weight of the cell's directions.
                        double error = 0, weight = by_bin ? 0.0 : 1.0;
                        for (std::size_t m = begin; m < end; ++m) {
                            const std::size_t b = table.bin_of_morton[m];
                            for (int c = 0; c < 3; ++c)
                                error =
                                    std::max(error, std::abs(double(fine[b * 3 + c]) - mean[c]));
                            if (by_bin) weight = std::max(weight, double(by_bin[b]));
                        }
                        error *= kPi * weight;
                        if (error * scale > eps) {
                            const std::size_t quarter = (end - begin) / 4;
                            for (std::size_t q = 0; q < 4; ++q)
                                self(self, begin + q * quarter, begin + (q + 1) * quarter);
                            return;
                        }
                    }
                    out.push_back(std::uint16_t(begin));
                };
                const std::size_t first = cell_first_[slot], count = cell_count_[slot];
                for (std::size_t k = 0; k < count; ++k)
                    split(split, cell_start_[first + k],
                          k + 1 < count ? cell_start_[first + k + 1] : bins);
                values[slot].resize(out.size() * 3);
                Restrict(table, fine, out, values[slot].data());
            });
    });
    const std::size_t before = cell_start_.size();
    cell_start_.clear();
    radiance_.clear();
    for (std::size_t slot = 0; slot < slot_node_.size(); ++slot) {
        cell_first_[slot] = std::uint32_t(cell_start_.size());
        cell_count_[slot] = std::uint32_t(starts[slot].size());
        cell_start_.insert(cell_start_.end(), starts[slot].begin(), starts[slot].end());
        radiance_.insert(radiance_.end(), values[slot].begin(), values[slot].end());
        IndexBlocks(std::uint32_t(slot));
    }
    const std::size_t added = (cell_start_.size() - before) * 3;
    Log::Info("glossy directions: {} cells over {} elements ({} added)", cell_start_.size(),
              slot_node_.size(), cell_start_.size() - before);
    return added;
}

double GlossyTransport::Pull(RadiositySystem& system) {
    SyncSlots(system);
    const Hierarchy& h = system.hierarchy();
    if (!tables_built_ && h.size() > h.surface_count() && !h.IsElement(NodeId(h.surface_count())))
        BuildClusterTables(system);
    if (!gathering_) return 0;
    gathering_ = false;
    std::vector<NodeId> roots;
    for (std::uint32_t s = 0; s < surfaces_.size(); ++s)
        if (surfaces_[s].resolution > 0) roots.push_back(NodeId(s));
    // What module receivers (clusters) above each glossy surface root pass down, by direction.
    if (system.NodeExtension()) {
        tbb::parallel_for(std::size_t(0), roots.size(), [&](std::size_t i) {
            thread_local std::vector<IncomingIrradiance> arriving;
            system.DirectionalIrradiance(std::uint32_t(roots[i]), arriving);
            const SurfaceData& sd = surfaces_[roots[i]];
            float* in = incoming_.data() + offset_[slot_[roots[i]]];
            for (const IncomingIrradiance& a : arriving)
                BinIncoming(sd, in, a.toward_source, a.irradiance);
        });
    }
    std::vector<double> change(surfaces_.size(), 0.0);
    // Glossy radiance gathered at each node: the BRDF table applied to its incoming irradiance.
    tbb::parallel_for(std::size_t(0), slot_node_.size(), [&](std::size_t slot) {
        const SurfaceData& sd = surfaces_[h.Surface(slot_node_[slot])];
        const std::size_t bins = std::size_t(Bins(sd.resolution));
        const float* in = incoming_.data() + offset_[slot];
        float* g = gathered_.data() + offset_[slot];
        std::fill(g, g + bins * 3, 0.0f);
        for (std::size_t row = 0; row < bins; ++row) {
            const float h0 = in[row * 3], h1 = in[row * 3 + 1], h2 = in[row * 3 + 2];
            if (h0 == 0 && h1 == 0 && h2 == 0) continue;
            const BrdfTable& table = *sd.table;
            for (std::uint32_t e = table.row_offset[row]; e < table.row_offset[row + 1]; ++e) {
                float* out = g + std::size_t(table.column[e]) * 3;
                const float* t = table.value.data() + std::size_t(e) * 3;
                out[0] += t[0] * h0;
                out[1] += t[1] * h1;
                out[2] += t[2] * h2;
            }
        }
    });
    tbb::parallel_for(std::size_t(0), roots.size(), [&](std::size_t i) {
        const BrdfTable& table = *surfaces_[roots[i]].table;
        thread_local std::vector<float> restricted;
        ForEachFineRadiance(
            system, roots[i], [&](std::uint32_t slot, NodeId node, const float* fine, bool leaf) {
                const std::size_t first = cell_first_[slot], count = cell_count_[slot];
                restricted.resize(count * 3);
                Restrict(table, fine, {cell_start_.data() + first, count}, restricted.data());
                float* L = radiance_.data() + first * 3;
                // Every node's cells count: an inner node (a link source) may hold finer
                // cells than its leaves.
                for (std::size_t k = 0; k < count * 3; ++k)
                    change[i] = std::max(change[i], double(std::abs(restricted[k] - L[k])));
                if (leaf) {
                    // A bound for the oracle: the largest value of the full-grid radiance below.
                    max_[slot] = *std::max_element(fine, fine + table.morton.size() * 3);
                } else {
                    float largest = 0;
                    for (NodeId child : h.Children(node))
                        largest = std::max(largest, max_[slot_[child]]);
                    max_[slot] = largest;
                }
                std::copy(restricted.begin(), restricted.end(), L);
            });
    });
    UpdateClusterTables(system);
    // As a radiosity, like the core's B changes.
    return kPi * *std::max_element(change.begin(), change.end());
}

void GlossyTransport::ResetToEmission(RadiositySystem& system) {
    SyncSlots(system);
    std::fill(radiance_.begin(), radiance_.end(), 0.0f);
    std::fill(gathered_.begin(), gathered_.end(), 0.0f);
    std::fill(incoming_.begin(), incoming_.end(), 0.0f);
    std::fill(max_.begin(), max_.end(), 0.0f);
    std::fill(cluster_intensity_.begin(), cluster_intensity_.end(), 0.0f);
    std::fill(cluster_max_.begin(), cluster_max_.end(), 0.0f);
    gathering_ = false;
}

int GlossyTransport::SphereBin(const Vec3& direction) const {
    const int m = sphere_n_;
    const int hemisphere = direction.z >= 0 ? 0 : 1;
    const Vec3 up{direction.x, direction.y, std::max(std::abs(direction.z), 1e-9)};
    const Vec2 uv = HemisphereToUnitSquare(up);
    const int i = std::clamp(int(uv.x * m), 0, m - 1), j = std::clamp(int(uv.y * m), 0, m - 1);
    return hemisphere * m * m + j * m + i;
}

void GlossyTransport::BuildClusterTables(const RadiositySystem& system) {
    tables_built_ = true;
    const Hierarchy& h = system.hierarchy();
    const int m = sphere_n_;
    std::vector<float> unused;
    BinMeasures(m, sphere_solid_angle_, unused);
    // Which module nodes hold a table: those above a glossy surface (children come first).
    cluster_table_.assign(h.size(), kNoSlot);
    for (NodeId node = 0; node < h.size(); ++node) {
        if (h.IsElement(node)) continue;
        double peak = 0, lobe = kPi;
        bool glossy = false;
        for (NodeId child : h.Children(node)) {
            if (h.IsElement(child)) {
                const SurfaceData& sd = surfaces_[h.Surface(child)];
                if (sd.resolution == 0) continue;
                glossy = true;
                peak = std::max(peak, sd.peak);
                lobe = std::min(lobe, sd.lobe_width);
            } else if (cluster_table_[child] != kNoSlot) {
                glossy = true;
                peak = std::max(peak, double(cluster_peak_[cluster_table_[child]]));
                lobe = std::min(lobe, double(cluster_lobe_[cluster_table_[child]]));
            }
        }
        if (!glossy) continue;
        cluster_table_[node] = std::uint32_t(cluster_node_.size());
        cluster_node_.push_back(node);
        cluster_peak_.push_back(float(peak));
        cluster_lobe_.push_back(float(lobe));
    }
    cluster_intensity_.assign(cluster_node_.size() * std::size_t(2 * m * m) * 3, 0.0f);
    cluster_max_.assign(cluster_node_.size(), 0.0f);
    // Each glossy surface's bins on the sphere bins; surfaces with the same frame and grid
    // (a tiled floor) share one projection.
    surface_projection_.assign(surfaces_.size(), kNoSlot);
    std::map<std::array<double, 7>, std::uint32_t> shared;
    for (std::uint32_t i = 0; i < surfaces_.size(); ++i) {
        const SurfaceData& sd = surfaces_[i];
        if (sd.resolution == 0) continue;
        const std::array<double, 7> key{double(sd.resolution), sd.frame.s.x, sd.frame.s.y,
                                        sd.frame.s.z,          sd.frame.n.x, sd.frame.n.y,
                                        sd.frame.n.z};
        const auto [it, added] = shared.emplace(key, std::uint32_t(projections_.size()));
        surface_projection_[i] = it->second;
        if (!added) continue;
        SphereProjection p;
        const int n = sd.resolution;
        constexpr int kSub = 2;
        for (int b = 0; b < Bins(n); ++b) {
            for (int sy = 0; sy < kSub; ++sy) {
                for (int sx = 0; sx < kSub; ++sx) {
                    const Vec3 w = sd.frame.FromLocal(BinDirection(b, n, sx, sy, kSub));
                    const int to = SphereBin(w);
                    const float weight = sd.table->projected[std::size_t(b)] / (kSub * kSub) /
                                         sphere_solid_angle_[std::size_t(to % (m * m))];
                    if (!p.to.empty() && p.from.back() == std::uint32_t(b) &&
                        p.to.back() == std::uint32_t(to)) {
                        p.weight.back() += weight;
                        continue;
                    }
                    p.from.push_back(std::uint32_t(b));
                    p.to.push_back(std::uint32_t(to));
                    p.weight.push_back(weight);
                }
            }
        }
        projections_.push_back(std::move(p));
    }
    Log::Info("glossy clusters: {} intensity tables of 2×{}² bins, {} surface projections",
              cluster_node_.size(), m, projections_.size());
}

void GlossyTransport::UpdateClusterTables(const RadiositySystem& system) {
    if (cluster_node_.empty()) return;
    const Hierarchy& h = system.hierarchy();
    const std::size_t size = std::size_t(2 * sphere_n_ * sphere_n_) * 3;
    std::fill(cluster_intensity_.begin(), cluster_intensity_.end(), 0.0f);
    std::vector<float> fine;
    // Tables in node order: a cluster's child clusters are done before it.
    for (std::size_t t = 0; t < cluster_node_.size(); ++t) {
        float* table = cluster_intensity_.data() + t * size;
        for (NodeId child : h.Children(cluster_node_[t])) {
            if (h.IsElement(child)) {
                const std::uint32_t s = h.Surface(child);
                if (surfaces_[s].resolution == 0) continue;
                const SphereProjection& p = projections_[surface_projection_[s]];
                Expand(slot_[child], *surfaces_[s].table, fine);
                const float* L = fine.data();
                const float area = h.node(child).area;
                for (std::size_t e = 0; e < p.to.size(); ++e) {
                    const float w = area * p.weight[e];
                    const float* from = L + std::size_t(p.from[e]) * 3;
                    float* to = table + std::size_t(p.to[e]) * 3;
                    for (int c = 0; c < 3; ++c) to[c] += w * from[c];
                }
            } else if (cluster_table_[child] != kNoSlot) {
                const float* from = cluster_intensity_.data() + cluster_table_[child] * size;
                for (std::size_t k = 0; k < size; ++k) table[k] += from[k];
            }
        }
        const float area = h.node(cluster_node_[t]).area;
        cluster_max_[t] = area > 0 ? *std::max_element(table, table + size) / area : 0.0f;
    }
}

Rgb GlossyTransport::DirectionalIntensity(const RadiositySystem& system, NodeId node,
                                          const Vec3& direction) const {
    (void)system;
    if (node >= cluster_table_.size() || cluster_table_[node] == kNoSlot) return {};
    const std::size_t size = std::size_t(2 * sphere_n_ * sphere_n_) * 3;
    const float* v = cluster_intensity_.data() + cluster_table_[node] * size +
                     std::size_t(SphereBin(direction)) * 3;
    return {v[0], v[1], v[2]};
}

float GlossyTransport::MaxOutgoingRadiance(const RadiositySystem& system, NodeId node) const {
    if (!system.hierarchy().IsElement(node))
        return node < cluster_table_.size() && cluster_table_[node] != kNoSlot
                   ? cluster_max_[cluster_table_[node]]
                   : 0.0f;
    const std::uint32_t slot = SlotOf(system, node);
    return slot == kNoSlot ? 0.0f : max_[slot];
}

double GlossyTransport::DirectionalReflectance(const RadiositySystem& system, NodeId node,
                                               double angular_size) const {
    const Hierarchy& h = system.hierarchy();
    if (h.IsElement(node)) {
        const SurfaceData& sd = surfaces_[h.Surface(node)];
        if (sd.resolution == 0) return 0;
        return sd.peak * std::min(1.0, angular_size / sd.lobe_width);
    }
    if (node >= cluster_table_.size() || cluster_table_[node] == kNoSlot) return 0;
    const std::uint32_t t = cluster_table_[node];
    return cluster_peak_[t] * std::min(1.0, angular_size / double(cluster_lobe_[t]));
}

Rgb GlossyTransport::DirectionalAlbedo(const RadiositySystem& system, NodeId node) const {
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(node)) return {};
    const SurfaceData& sd = surfaces_[h.Surface(node)];
    return sd.resolution > 0 ? sd.brdf.glossy() : Rgb{};
}

Rgb GlossyTransport::OutgoingRadiance(const RadiositySystem& system, NodeId node,
                                      const Vec3& direction) const {
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(node)) return {};
    const std::uint32_t surface = h.Surface(node);
    const int bin = Bin(surface, direction);
    if (bin < 0) return {};
    const std::uint32_t slot = SlotOf(system, node);
    if (slot == kNoSlot) return {};
    const NodeId owner = slot_node_[slot];
    if (h.node(owner).IsLeaf() || owner != node) {
        // A leaf's full-grid radiance is what it and its ancestors gathered (pushed down
        // unchanged), exact in every bin: finer than its cells, which its links read.
        Rgb sum;
        for (NodeId a = owner; a != kNoNode && slot_[a] != kNoSlot; a = h.node(a).parent) {
            const float* g = gathered_.data() + offset_[slot_[a]] + std::size_t(bin) * 3;
            sum += Rgb(g[0], g[1], g[2]);
        }
        return sum;
    }
    const float* L = RadianceAt(slot, surfaces_[surface].table->morton[std::size_t(bin)]);
    return {L[0], L[1], L[2]};
}

Rgb GlossyTransport::Weighted(const RadiositySystem& system, NodeId node,
                              const std::vector<float> BrdfTable::*weights) const {
    const std::uint32_t slot = SlotOf(system, node);
    if (slot == kNoSlot) return {};
    const BrdfTable& table = *surfaces_[system.hierarchy().Surface(node)].table;
    const std::vector<float>& w = table.*weights;
    const std::size_t first = cell_first_[slot], count = cell_count_[slot];
    double sum[3] = {0, 0, 0};
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t end = k + 1 < count ? cell_start_[first + k + 1] : w.size();
        double weight = 0;
        for (std::size_t m = cell_start_[first + k]; m < end; ++m)
            weight += w[table.bin_of_morton[m]];
        const float* L = radiance_.data() + (first + k) * 3;
        for (int c = 0; c < 3; ++c) sum[c] += weight * L[c];
    }
    return {float(sum[0]), float(sum[1]), float(sum[2])};
}

Rgb GlossyTransport::AverageRadiance(const RadiositySystem& system, NodeId node) const {
    return Weighted(system, node, &BrdfTable::solid_angle) * float(1 / (2 * kPi));
}

Rgb GlossyTransport::ReflectedRadiosity(const RadiositySystem& system, NodeId node) const {
    return Weighted(system, node, &BrdfTable::projected);
}

// The adjoint of Gather and Pull for the importance solve, transposed term by term. Forward, a
// link r ← s brings the irradiance H = K (B_s + π L_s(cell)) (the source cell's ∫cosθ dω-
// weighted mean of its full-grid radiance), binned bilinearly into r's incoming rows; Pull
// applies the BRDF table, L_g,r(k) += Σ_j f(j, k) in_r(j), pushes gathered radiance down
// unchanged and pulls it up area-weighted. So with ψ(k) the importance density of a node's
// π L(k) (its area mean over the leaves below, as the forward pull averages them), the link's
// irradiance is worth A_r (ρ_d ψ_B + Σ_q w_q R(j_q)), R(j) = Σ_k π f(j, k) ψ(k) the reflected
// importance of incoming row j; that importance goes to the source cell's bins with the share
// ∫cosθ dω(bin) / ∫cosθ dω(cell), as a density over the source's area, and what a node gathers
// passes down unchanged to its leaves, where the camera's direct importance joins it.
class GlossyTransport::Adjoint final : public DirectionalAdjoint {
  public:
    Adjoint(const RadiositySystem& system, const GlossyTransport& gt) : system_(system), gt_(gt) {
        const std::size_t bins = gt.gathered_.size() / 3, slots = gt.slot_node_.size();
        direct_.assign(bins, 0.0);
        psi_.assign(bins, 0.0);
        gathered_.assign(bins, 0.0);
        reflected_.assign(bins, 0.0);
        cell_gathered_.assign(gt.cell_start_.size(), 0.0);
        uniform_.assign(slots, 0.0);
        total_.assign(slots, 0.0);
        for (std::uint32_t s = 0; s < gt.surfaces_.size(); ++s)
            if (gt.surfaces_[s].resolution > 0 && s < gt.slot_.size() && gt.slot_[s] != kNoSlot)
                roots_.push_back(NodeId(s));
        // What every sweep asks of the module's own links, looked up once: the receiver's
        // incoming rows and bilinear weights, and the source cell the link reads.
        const LinkStore& store = system.links();
        const std::vector<Link>& links = store.links();
        const LinkKind kind = gt.link_kind();
        link_rows_.assign(links.size(), LinkRows{});
        link_cell_.assign(links.size(), kNoCell);
        tbb::parallel_for(std::size_t(0), links.size(), [&](std::size_t i) {
            const Link& l = links[i];
            if (l.kind != kind) return;
            const std::span<const float> rec = store.Block(l, kRecordSize);
            if (const std::uint32_t slot = Slot(l.receiver); slot != kNoSlot) {
                const SurfaceData& sd = gt.surfaces_[system.hierarchy().Surface(l.receiver)];
                int rows[4];
                float w[4];
                if (IncomingRows(sd.frame.ToLocal(Vec3(rec[1], rec[2], rec[3])), sd.resolution,
                                 rows, w)) {
                    // Rows (j0, i0), (j0, i1), (j1, i0), (j1, i1): the first and the steps.
                    LinkRows& r = link_rows_[i];
                    r.first = std::uint16_t(rows[0]);
                    r.step_i = std::uint8_t(rows[1] - rows[0]);
                    r.step_j = std::uint16_t(rows[2] - rows[0]);
                    r.tx = w[1] + w[3];
                    r.ty = w[2] + w[3];
                }
            }
            const int code = int(rec[4]);
            if (code < 0) return;
            // The cells of the source's own slot, which Gather() reads.
            const std::uint32_t slot = Slot(l.source);
            if (slot != kNoSlot)
                link_cell_[i] = gt.cell_first_[slot] + gt.CellIndex(slot, std::uint32_t(code));
        });
        // Each table's largest channel per entry, the reflectance importance passes back with.
        for (const auto& table : gt.tables_) {
            std::vector<float>& largest = table_max_[table.get()];
            largest.resize(table->column.size());
            for (std::size_t e = 0; e < largest.size(); ++e)
                largest[e] = std::max(
                    {table->value[3 * e], table->value[3 * e + 1], table->value[3 * e + 2]});
        }
        cell_slot_.resize(gt.cell_start_.size());
        for (std::uint32_t slot = 0; slot < slots; ++slot)
            for (std::uint32_t c = 0; c < gt.cell_count_[slot]; ++c)
                cell_slot_[gt.cell_first_[slot] + c] = slot;
    }

    bool IsDirectional(NodeId node) const override { return Slot(node) != kNoSlot; }

    void AddDirect(NodeId leaf, const Vec3& toward_eye, double density) override {
        const std::uint32_t slot = Slot(leaf);
        if (slot == kNoSlot) return;
        const int bin = gt_.Bin(system_.hierarchy().Surface(leaf), toward_eye);
        if (bin >= 0) direct_[Base(slot) + std::size_t(bin)] += density;
    }

    void BeginSweep() override {
        const Hierarchy& h = system_.hierarchy();
        tbb::parallel_for(std::size_t(0), gt_.slot_node_.size(), [&](std::size_t slot) {
            const BrdfTable& table = *gt_.surfaces_[h.Surface(gt_.slot_node_[slot])].table;
            const std::size_t bins = table.morton.size(), base = Base(std::uint32_t(slot));
            const double* psi = psi_.data() + base;
            double* r = reflected_.data() + base;
            if (!(total_[slot] > 0)) {  // no importance (ψ ≥ 0): nothing to reflect back
                std::fill(r, r + bins, 0.0);
                return;
            }
            const float* largest = table_max_.at(&table).data();
            for (std::size_t row = 0; row < bins; ++row) {
                double sum = 0;
                for (std::uint32_t e = table.row_offset[row]; e < table.row_offset[row + 1]; ++e)
                    sum += double(largest[e]) * psi[table.column[e]];
                r[row] = kPi * sum;
            }
        });
    }

    double ReceiverImportance(NodeId node, const Vec3& toward_source) const override {
        const std::uint32_t slot = Slot(node);
        if (slot == kNoSlot) return 0;
        const SurfaceData& sd = gt_.surfaces_[system_.hierarchy().Surface(node)];
        int rows[4];
        float w[4];
        if (!IncomingRows(sd.frame.ToLocal(toward_source), sd.resolution, rows, w)) return 0;
        const double* r = reflected_.data() + Base(slot);
        double sum = 0;
        for (int q = 0; q < 4; ++q) sum += double(w[q]) * r[rows[q]];
        return sum;
    }

    double LinkReceiverImportance(std::size_t link_index) const override {
        const LinkRows& rows = link_rows_[link_index];
        if (!(rows.tx >= 0)) return 0;
        const double* r = reflected_.data() +
                          Base(Slot(system_.links().links()[link_index].receiver)) + rows.first;
        const double tx = rows.tx, ty = rows.ty;
        return (1 - ty) * ((1 - tx) * r[0] + tx * r[rows.step_i]) +
               ty * ((1 - tx) * r[rows.step_j] + tx * r[rows.step_j + rows.step_i]);
    }

    double MeanReceiverImportance(NodeId node) const override {
        const std::uint32_t slot = Slot(node);
        if (slot == kNoSlot) return 0;
        const BrdfTable& table = *gt_.surfaces_[system_.hierarchy().Surface(node)].table;
        const double* r = reflected_.data() + Base(slot);
        double sum = 0;
        for (std::size_t j = 0; j < table.projected.size(); ++j) sum += table.projected[j] * r[j];
        return sum / kPi;
    }

    void GatherAtSource(std::size_t link_index, double importance) override {
        const std::uint32_t cell = link_cell_[link_index];
        if (cell == kNoCell) return;
        const double area = system_.hierarchy().node(gt_.slot_node_[cell_slot_[cell]]).area;
        if (area > 0) cell_gathered_[cell] += importance / area;
    }

    void GatherToward(NodeId node, const Vec3& direction, double importance) override {
        // As OutgoingRadiance() reads it: a leaf's full-grid bin, an inner node's cell.
        const std::uint32_t slot = Slot(node);
        const Hierarchy& h = system_.hierarchy();
        const double area = h.node(node).area;
        if (slot == kNoSlot || !(area > 0)) return;
        const int bin = gt_.Bin(h.Surface(node), direction);
        if (bin < 0) return;
        if (h.node(node).IsLeaf()) {
            gathered_[Base(slot) + std::size_t(bin)] += importance / area;
        } else {
            const BrdfTable& table = *gt_.surfaces_[h.Surface(node)].table;
            cell_gathered_[gt_.cell_first_[slot] +
                           gt_.CellIndex(slot, table.morton[std::size_t(bin)])] +=
                importance / area;
        }
    }

    void GatherUniform(NodeId node, double importance) override {
        const std::uint32_t slot = Slot(node);
        const double area = system_.hierarchy().node(node).area;
        if (slot != kNoSlot && area > 0) uniform_[slot] += importance / area;
    }

    std::pair<double, double> EndSweep() override {
        const Hierarchy& h = system_.hierarchy();
        std::vector<double> change(roots_.size(), 0.0), scale(roots_.size(), 0.0);
        tbb::parallel_for(std::size_t(0), roots_.size(), [&](std::size_t i) {
            const BrdfTable& table = *gt_.surfaces_[roots_[i]].table;
            const std::size_t bins = table.morton.size();
            const std::size_t levels = std::size_t(h.MaxLevel(roots_[i])) + 1;
            // Per tree level, as in ForEachFineRadiance(): what a node passes down (row l + 1)
            // and its pulled importance (row l).
            std::vector<double> pushed((levels + 1) * bins, 0.0), pulled(levels * bins);
            auto recurse = [&](auto&& self, NodeId node) -> void {
                const std::uint32_t slot = gt_.slot_[node];
                const std::size_t base = Base(slot), level = h.node(node).level;
                double* g = gathered_.data() + base;
                // The cells' importance to their bins by ∫cosθ dω, and the spread one.
                const std::size_t first = gt_.cell_first_[slot], count = gt_.cell_count_[slot];
                for (std::size_t c = 0; c < count; ++c) {
                    const double v = cell_gathered_[first + c];
                    if (v == 0) continue;
                    const std::size_t begin = gt_.cell_start_[first + c],
                                      end = c + 1 < count ? gt_.cell_start_[first + c + 1] : bins;
                    double weight = 0;
                    for (std::size_t m = begin; m < end; ++m)
                        weight += table.projected[table.bin_of_morton[m]];
                    if (!(weight > 0)) continue;
                    for (std::size_t m = begin; m < end; ++m) {
                        const std::size_t b = table.bin_of_morton[m];
                        g[b] += v * table.projected[b] / weight;
                    }
                    cell_gathered_[first + c] = 0;
                }
                if (uniform_[slot] != 0) {
                    for (std::size_t b = 0; b < bins; ++b)
                        g[b] += uniform_[slot] * table.projected[b] / kPi;
                    uniform_[slot] = 0;
                }
                const double* above = pushed.data() + level * bins;
                double* total = pushed.data() + (level + 1) * bins;
                for (std::size_t b = 0; b < bins; ++b) total[b] = above[b] + g[b];
                double* psi = pulled.data() + level * bins;
                if (h.node(node).IsLeaf()) {
                    const double* direct = direct_.data() + base;
                    for (std::size_t b = 0; b < bins; ++b) {
                        psi[b] = direct[b] + total[b];
                        // In the units of the weights (ψ π / ∫cosθ dω), comparable with ψ_B.
                        scale[i] = std::max(scale[i], total[b] * kPi / table.projected[b]);
                    }
                } else {
                    const double area = h.node(node).area;
                    std::fill(psi, psi + bins, 0.0);
                    for (NodeId child : h.Children(node)) {
                        // Only nodes the module has synced take part (Pull() syncs them all).
                        if (child >= gt_.slot_.size() || gt_.slot_[child] == kNoSlot) continue;
                        self(self, child);
                        const double w = area > 0 ? h.node(child).area / area : 0.25;
                        const double* pc = pulled.data() + (level + 1) * bins;
                        for (std::size_t b = 0; b < bins; ++b) psi[b] += w * pc[b];
                    }
                }
                double* kept = psi_.data() + base;
                double sum = 0;
                for (std::size_t b = 0; b < bins; ++b) {
                    change[i] =
                        std::max(change[i], std::abs(psi[b] - kept[b]) * kPi / table.projected[b]);
                    kept[b] = psi[b];
                    sum += psi[b];
                }
                total_[slot] = sum;
                std::fill(g, g + bins, 0.0);
            };
            recurse(recurse, roots_[i]);
        });
        if (roots_.empty()) return {0.0, 0.0};
        return {*std::max_element(change.begin(), change.end()),
                *std::max_element(scale.begin(), scale.end())};
    }

    double TotalImportance(NodeId node) const override {
        const std::uint32_t slot = Slot(node);
        return slot == kNoSlot ? 0.0 : total_[slot];
    }

    std::vector<float> BinWeights(double mean) const override {
        const Hierarchy& h = system_.hierarchy();
        std::vector<float> out(psi_.size(), 0.0f);
        if (!(mean > 0)) return out;
        for (std::size_t slot = 0; slot < gt_.slot_node_.size(); ++slot) {
            const BrdfTable& table = *gt_.surfaces_[h.Surface(gt_.slot_node_[slot])].table;
            const std::size_t base = Base(std::uint32_t(slot));
            for (std::size_t b = 0; b < table.projected.size(); ++b)
                out[base + b] = float(psi_[base + b] * kPi / (table.projected[b] * mean));
        }
        return out;
    }

  private:
    std::uint32_t Slot(NodeId node) const {
        return node < gt_.slot_.size() ? gt_.slot_[node] : kNoSlot;
    }
    std::size_t Base(std::uint32_t slot) const { return gt_.offset_[slot] / 3; }

    const RadiositySystem& system_;
    const GlossyTransport& gt_;
    std::vector<NodeId> roots_;  // glossy surface roots
    // Per slot × bins of its surface's grid (at offset_ / 3): the camera's direct importance,
    // the importance density ψ, what links gathered this sweep, the reflected importance R.
    std::vector<double> direct_, psi_, gathered_, reflected_;
    std::vector<double> cell_gathered_;  // per cell: density gathered on the cell's mean
    std::vector<double> uniform_;        // per slot: density spread over all directions
    std::vector<double> total_;          // per slot: Σ_bins ψ
    // Per link of the module's own (others unused): the receiver's incoming rows and weights
    // (valid when it is glossy and the light comes from above it) and the source cell read.
    struct LinkRows {
        float tx = -1, ty = 0;  // bilinear weights along i and j; tx < 0: none
        std::uint16_t first = 0, step_j = 0;
        std::uint8_t step_i = 0;
    };
    static constexpr std::uint32_t kNoCell = 0xffffffffu;
    std::vector<LinkRows> link_rows_;
    std::vector<std::uint32_t> link_cell_;
    std::vector<std::uint32_t> cell_slot_;  // per cell: its slot
    std::map<const BrdfTable*, std::vector<float>> table_max_;
};

std::unique_ptr<DirectionalAdjoint> GlossyTransport::MakeDirectionalAdjoint(
    const RadiositySystem& system) const {
    return std::make_unique<Adjoint>(system, *this);
}

std::size_t GlossyTransport::MemoryBytes() const {
    std::size_t bytes =
        (radiance_.size() + gathered_.size() + incoming_.size() + max_.size()) * sizeof(float) +
        (slot_.size() + cell_first_.size() + cell_count_.size()) * sizeof(std::uint32_t) +
        (cell_start_.size() + slot_bins_.size() + block_cell_.size()) * sizeof(std::uint16_t) +
        offset_.size() * sizeof(std::size_t) + slot_node_.size() * sizeof(NodeId);
    for (const auto& t : tables_)
        bytes += (t->value.size() + t->solid_angle.size() + t->projected.size()) * sizeof(float) +
                 (t->column.size() + t->row_offset.size()) * sizeof(std::uint32_t) +
                 (t->morton.size() + t->bin_of_morton.size()) * sizeof(std::uint16_t);
    bytes += surfaces_.capacity() * sizeof(SurfaceData);
    bytes += (cluster_intensity_.size() + cluster_max_.size() + cluster_peak_.size() +
              cluster_lobe_.size() + sphere_solid_angle_.size()) *
                 sizeof(float) +
             (cluster_table_.size() + surface_projection_.size()) * sizeof(std::uint32_t) +
             cluster_node_.size() * sizeof(NodeId);
    for (const SphereProjection& p : projections_)
        bytes +=
            (p.from.size() + p.to.size()) * sizeof(std::uint32_t) + p.weight.size() * sizeof(float);
    return bytes;
}

}  // namespace wavelux
