#include "radiance/glossy_transport.h"

#include "bsdf/lobe_resolution.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "radiance/glossy_oracle.h"
#include "scene/scene.h"
#include "system/importance_weights.h"
#include "system/node_module.h"
#include "system/radiosity_system.h"
#include "util/error.h"
#include "util/log.h"
#include "util/math.h"

namespace wavelux {

GlossyTransport::GlossyTransport(const RadiositySystem& system, const GlossySettings& settings)
    : ElementTransport(1), clusters_(settings.cluster_resolution) {
    adaptive_ = settings.adaptive;
    start_resolution_ = settings.start_resolution;
    const Scene& scene = system.scene();
    surfaces_.resize(scene.surfaces.size());
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
        const Surface& surf = scene.surfaces[i];
        const Material& m = scene.materials[surf.material];
        GlossySurface& sd = surfaces_[i];
        sd.brdf = Brdf::FromMaterial(m);
        sd.frame = ShadingFrame(surf.normal, m);
        if (sd.brdf.IsDiffuse()) continue;
        // A lobe no grid resolves is sharp: its table keeps each bin's exact share of the
        // reflected power (bsdf/lobe_resolution.h), so it is as wide as the finest grid's bin,
        // and so are its width and peak as the oracle sees them (set from the table below).
        const double lobe_width = sd.brdf.LobeWidth();
        sd.resolution =
            LobeGridResolution(lobe_width, settings.min_resolution, settings.max_resolution);
        sd.sharp = IsSharpLobe(lobe_width, settings.max_resolution);
        sd.lobe_width = sd.sharp ? GridLobeWidth(sd.resolution) : lobe_width;
        sd.peak = kPi * sd.brdf.EvaluateGlossy({0, 0, 1}, {0, 0, 1}).Max();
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
    tbb::parallel_for(std::size_t(0), tables_.size(), [&](std::size_t t) {
        const GlossySurface& owner = surfaces_[owners[t]];
        *tables_[t] = BuildBrdfTable(owner.brdf, owner.resolution, owner.sharp);
    });
    for (GlossySurface& sd : surfaces_)
        if (sd.sharp) {
            // A Phong lobe of half-width w has n = 2 ln 2 / w² and peak π f = ρ (n + 2) / 2.
            const double w = sd.lobe_width;
            sd.peak = sd.brdf.glossy().Max() * (std::log(2.0) / (w * w) + 1);
            sd.oracle_scale = std::min(1.0, sd.peak / (kPi * TablePeak(*sd.table)));
        }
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
    for (const GlossySurface& sd : t->surfaces_) any = any || sd.resolution > 0;
    if (!any) throw SettingsError("glossy radiance: the scene has no glossy surface");
    GlossyTransport& ref = *t;
    system.Attach(std::move(t));
    return ref;
}

bool GlossyTransport::ClaimsElementPair(const RadiositySystem& system, NodeId receiver,
                                        NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    return h.IsElement(receiver) && h.IsElement(source) &&
           (IsGlossy(h.Surface(receiver)) || IsGlossy(h.Surface(source)));
}

std::unique_ptr<Oracle> GlossyTransport::MakeOracle(const Oracle& element_oracle,
                                                    ErrorNorm norm) const {
    return std::make_unique<GlossyOracle>(element_oracle, *this, norm);
}

int GlossyTransport::Bin(std::uint32_t surface, const Vec3& direction) const {
    const GlossySurface& sd = surfaces_[surface];
    if (sd.resolution == 0) return -1;
    return LocalBin(sd.frame.ToLocal(direction), sd.resolution);
}

void GlossyTransport::Couple(const RadiositySystem& system, NodeId receiver, NodeId source,
                             float visibility, const LinkSampling& sampling,
                             std::span<float> record) const {
    // The Haar coupling K = F·V first, then at a glossy receiver the incoming rows of the
    // centre direction toward the source, and the source's bin.
    ElementTransport::Couple(system, receiver, source, visibility, sampling, record);
    const Hierarchy& h = system.hierarchy();
    const Vec3 d = Normalize(h.shape(source).ToPolygon().Centroid() -
                             h.shape(receiver).ToPolygon().Centroid());
    const GlossySurface& rd = surfaces_[h.Surface(receiver)];
    if (rd.resolution > 0)
        PackIncomingRows(rd.frame.ToLocal(d), rd.resolution, record.data() + 1);
    else
        record[1] = -1.0f, record[2] = record[3] = 0.0f;
    // The source's Morton code toward the receiver (its cells may change between passes). A
    // link from a sharp source reads the source's radiance averaged over the aligned block of
    // bins about as wide as the receiver seen from the source (level 0, a single bin,
    // otherwise): a sharp lobe's radiance changes within the receiver's extent, and one
    // direction's value would send it the light of that direction over all of its extent.
    const std::uint32_t ss = h.Surface(source);
    const int bin = Bin(ss, -d);
    record[4] = bin < 0 ? -1.0f : float(surfaces_[ss].table->morton[std::size_t(bin)]);
    int level = 0;
    if (surfaces_[ss].sharp) {
        const int n = surfaces_[ss].resolution;
        const double d2 = LengthSquared(h.shape(source).ToPolygon().Centroid() -
                                        h.shape(receiver).ToPolygon().Centroid());
        const double width = std::sqrt(h.node(receiver).area / std::max(d2, 1e-30));
        const double across = std::min(width, kPi) * n / kPi;  // bins, a bin being π/n wide
        while ((2 << level) <= across && (2 << level) <= n) ++level;
    }
    record[5] = float(level);
}

bool GlossyTransport::LinkCells(std::span<const float> rec, std::uint32_t* begin,
                                std::uint32_t* end) {
    const int code = int(rec[4]);
    if (code < 0) return false;
    const std::uint32_t size = 1u << (2 * int(rec[5]));
    *begin = std::uint32_t(code) & ~(size - 1);
    *end = *begin + size;
    return true;
}

std::size_t GlossyTransport::CellCount(NodeId node) const {
    const std::uint32_t slot = cells_.slot(node);
    return slot != kNoSlot ? cells_.count(slot) : 0;
}

int GlossyTransport::CellBins(const RadiositySystem& system, NodeId node,
                              const Vec3& direction) const {
    const std::uint32_t surface = system.hierarchy().Surface(node);
    const int bin = Bin(surface, direction);
    const std::uint32_t slot = cells_.slot(node);
    if (bin < 0 || slot == kNoSlot) return 0;
    const std::uint32_t code = surfaces_[surface].table->morton[std::size_t(bin)];
    const auto [begin, end] = cells_.Range(slot, cells_.CellIndex(slot, code));
    return int(end - begin);
}

Rgb GlossyTransport::CellRadiance(const RadiositySystem& system, NodeId node,
                                  const Vec3& direction) const {
    const std::uint32_t surface = system.hierarchy().Surface(node);
    const int bin = Bin(surface, direction);
    const std::uint32_t slot = cells_.slot(node);
    if (bin < 0 || slot == kNoSlot) return {};
    const float* L = cells_.RadianceAt(slot, surfaces_[surface].table->morton[std::size_t(bin)]);
    return {L[0], L[1], L[2]};
}

void GlossyTransport::SyncSlots(const RadiositySystem& system) {
    const Hierarchy& h = system.hierarchy();
    const std::size_t old = cells_.node_count();
    if (old >= h.size()) return;
    cells_.ResizeNodes(h.size());
    // With clusters, surface roots keep the full grid: their radiance feeds the clusters'
    // intensity tables, and a root's area-averaged radiance is smooth enough to stay coarse
    // where its elements are not.
    const bool full_roots = system.node_module() != nullptr;
    for (NodeId node = NodeId(old); node < h.size(); ++node) {
        if (!h.IsElement(node)) continue;
        const GlossySurface& sd = surfaces_[h.Surface(node)];
        if (sd.resolution == 0) continue;
        const std::size_t bins = std::size_t(GridBins(sd.resolution));
        offset_.push_back(gathered_.size());
        gathered_.resize(gathered_.size() + bins * 3, 0.0f);
        // A new element starts from its parent's cells and radiance (pushed down unchanged),
        // from the start grid below a full-grid root; a surface root from the start grid,
        // dark.
        const int start = adaptive_ ? std::min(start_resolution_, sd.resolution) : sd.resolution;
        const NodeId parent = h.node(node).parent;
        const std::uint32_t p = parent == kNoNode ? kNoSlot : cells_.slot(parent);
        if (p != kNoSlot && full_roots && parent < h.surface_count())
            cells_.AddRestricted(node, *sd.table, p, start);
        else if (p != kNoSlot)
            cells_.AddInherited(node, p);
        else
            cells_.AddStartGrid(node, bins, full_roots ? sd.resolution : start);
    }
    incoming_.resize(gathered_.size(), 0.0f);
    max_.resize(offset_.size(), 0.0f);
    // New slots inherit their parent's bound with its radiance.
    for (std::uint32_t slot = 0; slot < cells_.slot_count(); ++slot) {
        const NodeId parent = h.node(cells_.node(slot)).parent;
        if (cells_.node(slot) >= old && parent != kNoNode && cells_.slot(parent) != kNoSlot)
            max_[slot] = max_[cells_.slot(parent)];
    }
}

std::vector<NodeId> GlossyTransport::GlossyRoots() const {
    std::vector<NodeId> roots;
    for (std::uint32_t s = 0; s < surfaces_.size(); ++s)
        if (surfaces_[s].resolution > 0) roots.push_back(NodeId(s));
    return roots;
}

float GlossyTransport::MaxRadiance(NodeId node) const {
    const std::uint32_t slot = cells_.slot(node);
    return slot == kNoSlot ? 0 : max_[slot];
}

void GlossyTransport::BeginGather(const RadiositySystem& system) {
    SyncSlots(system);
    std::fill(incoming_.begin(), incoming_.end(), 0.0f);
    gathering_ = true;
}

void GlossyTransport::Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                             std::span<float> gathered) const {
    for (std::size_t index = first; index < first + count; ++index)
        GatherOne(system, index, gathered);
}

void GlossyTransport::AddIncoming(const GlossySurface& sd, std::uint32_t slot,
                                  const Vec3& toward_source, const Rgb& irradiance) const {
    BinIncoming(sd.frame.ToLocal(toward_source), sd.resolution, irradiance,
                incoming_.data() + offset_[slot]);
}

void GlossyTransport::GatherOne(const RadiositySystem& system, std::size_t index,
                                std::span<float> gathered) const {
    const LinkStore& store = system.links();
    const Link& l = store.links()[index];
    const std::span<const float> rec = store.Block(l, kRecordSize);
    const float k = rec[0];
    if (!(k > 0)) return;
    const Hierarchy& h = system.hierarchy();
    // Radiance the source sends toward the receiver, as a radiosity π L_s.
    Rgb sent = system.solution().Average(l.source);
    std::uint32_t begin = 0, end = 0;
    if (LinkCells(rec, &begin, &end)) {
        const std::uint32_t slot = cells_.SlotOf(h, l.source);
        if (slot != kNoSlot) {
            const float* L = cells_.radiance(slot);
            cells_.ForEachCellOver(slot, *surfaces_[h.Surface(l.source)].table, begin, end,
                                   [&](std::uint32_t k, double w) {
                                       for (int c = 0; c < 3; ++c)
                                           sent[c] += float(kPi * w) * L[3 * k + c];
                                   });
        }
    }
    const Rgb irradiance = sent * k;
    for (int c = 0; c < 3; ++c) gathered[std::size_t(c)] += irradiance[c];

    const GlossySurface& sd = surfaces_[h.Surface(l.receiver)];
    if (!gathering_ || sd.resolution == 0) return;
    const std::uint32_t slot = cells_.slot(l.receiver);
    if (slot == kNoSlot) return;
    // Binned by incoming direction: Pull() applies the table once per receiver.
    AddPackedIncoming(rec.data() + 1, sd.resolution, irradiance, incoming_.data() + offset_[slot]);
}

void GlossyTransport::ReceiveDirectional(const RadiositySystem& system, NodeId element,
                                         const Vec3& toward_source, const Rgb& irradiance) const {
    const std::uint32_t slot = cells_.slot(element);
    if (!gathering_ || slot == kNoSlot) return;
    AddIncoming(surfaces_[system.hierarchy().Surface(element)], slot, toward_source, irradiance);
}

template <typename Visit>
void GlossyTransport::ForEachFineRadiance(const RadiositySystem& system, NodeId root,
                                          Visit&& visit) const {
    const Hierarchy& h = system.hierarchy();
    const std::size_t size = surfaces_[root].table->bins() * 3;
    const std::size_t levels = std::size_t(h.MaxLevel(root)) + 1;
    // Per tree level: what a node of level l passes to its children (row l + 1; row 0 is zero,
    // nothing above the root) and a node's full-grid radiance (row l).
    thread_local std::vector<float> pushed, pulled;
    pushed.assign((levels + 1) * size, 0.0f);
    pulled.resize(levels * size);
    auto recurse = [&](auto&& self, NodeId node) -> void {
        const std::uint32_t slot = cells_.slot(node);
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
                                                  const ImportanceWeights* importance) {
    if (!adaptive_) return 0;
    // Slots are only appended, so a slot the importance solve knew lies inside its weights.
    const std::span<const float> directional =
        importance ? std::span<const float>(importance->directional) : std::span<const float>{};
    const Hierarchy& h = system.hierarchy();
    SyncSlots(system);
    const std::vector<NodeId> roots = GlossyRoots();
    // New cells and their radiance per slot: every old cell, split into quarters wherever the
    // solution's truncation error in it, normalized and importance-weighted, exceeds ε.
    std::vector<std::vector<std::uint16_t>> starts(cells_.slot_count());
    std::vector<std::vector<float>> values(cells_.slot_count());
    tbb::parallel_for(std::size_t(0), roots.size(), [&](std::size_t i) {
        const BrdfTable& table = *surfaces_[roots[i]].table;
        const std::size_t bins = table.bins();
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
                        const NodeId parent = h.node(cells_.node(s)).parent;
                        s = parent == kNoNode ? kNoSlot : cells_.slot(parent);
                    }
                    if (s != kNoSlot) by_bin = directional.data() + offset_[s] / 3;
                }
                if (importance && !by_bin) scale *= importance->Weight(h, node);
                cells_.Split(slot, table, fine, by_bin, scale, eps, starts[slot]);
                values[slot].resize(starts[slot].size() * 3);
                RestrictToCells(table, fine, starts[slot], values[slot].data());
            });
    });
    const std::size_t before = cells_.cell_count();
    cells_.Assign(starts, values);
    const std::size_t added = (cells_.cell_count() - before) * 3;
    Log::Info("glossy directions: {} cells over {} elements ({} added)", cells_.cell_count(),
              cells_.slot_count(), cells_.cell_count() - before);
    return added;
}

double GlossyTransport::Pull(RadiositySystem& system) {
    SyncSlots(system);
    const Hierarchy& h = system.hierarchy();
    if (!clusters_.built() && h.size() > h.surface_count() &&
        !h.IsElement(NodeId(h.surface_count())))
        clusters_.Build(h, surfaces_);
    if (!gathering_) return 0;
    gathering_ = false;
    const std::vector<NodeId> roots = GlossyRoots();
    // What module receivers (clusters) above each glossy surface root pass down, by direction.
    if (const NodeModule* nodes = system.node_module()) {
        tbb::parallel_for(std::size_t(0), roots.size(), [&](std::size_t i) {
            thread_local std::vector<IncomingIrradiance> arriving;
            arriving.clear();
            nodes->DirectionalIrradiance(system, std::uint32_t(roots[i]), arriving);
            const GlossySurface& sd = surfaces_[roots[i]];
            for (const IncomingIrradiance& a : arriving)
                AddIncoming(sd, cells_.slot(roots[i]), a.toward_source, a.irradiance);
        });
    }
    std::vector<double> change(surfaces_.size(), 0.0);
    // Glossy radiance gathered at each node: the BRDF table applied to its incoming irradiance.
    tbb::parallel_for(std::size_t(0), cells_.slot_count(), [&](std::size_t slot) {
        const GlossySurface& sd = surfaces_[h.Surface(cells_.node(std::uint32_t(slot)))];
        const std::size_t bins = std::size_t(GridBins(sd.resolution));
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
                const std::size_t count = cells_.count(slot);
                restricted.resize(count * 3);
                RestrictToCells(table, fine, cells_.starts(slot), restricted.data());
                float* L = cells_.radiance(slot);
                // The change of the node's glossy exitance, Σ_cells |ΔL| ∫cosθ dω over the
                // cell (the largest channel): a radiosity, like the core's B changes. Every
                // node counts: an inner node (a link source) may hold finer cells than its
                // leaves.
                double exitance_change = 0;
                for (std::size_t k = 0; k < count; ++k) {
                    float d = 0;
                    for (int c = 0; c < 3; ++c)
                        d = std::max(d, std::abs(restricted[3 * k + std::size_t(c)] -
                                                 L[3 * k + std::size_t(c)]));
                    const auto [begin, end] = cells_.Range(slot, k);
                    exitance_change += double(d) * table.ProjectedOver(begin, end);
                }
                change[i] = std::max(change[i], exitance_change);
                if (leaf) {
                    // A bound for the oracle: the largest value of the full-grid radiance below.
                    max_[slot] = *std::max_element(fine, fine + table.bins() * 3);
                } else {
                    float largest = 0;
                    for (NodeId child : h.Children(node))
                        largest = std::max(largest, max_[cells_.slot(child)]);
                    max_[slot] = largest;
                }
                std::copy(restricted.begin(), restricted.end(), L);
            });
    });
    clusters_.Update(h, surfaces_, cells_);
    return *std::max_element(change.begin(), change.end());
}

void GlossyTransport::ResetToEmission(RadiositySystem& system) {
    SyncSlots(system);
    cells_.ZeroRadiance();
    std::fill(gathered_.begin(), gathered_.end(), 0.0f);
    std::fill(incoming_.begin(), incoming_.end(), 0.0f);
    std::fill(max_.begin(), max_.end(), 0.0f);
    clusters_.Reset();
    gathering_ = false;
}

Rgb GlossyTransport::DirectionalIntensity(const RadiositySystem& system, NodeId node,
                                          const Vec3& direction) const {
    (void)system;
    return clusters_.Intensity(node, direction);
}

float GlossyTransport::MaxOutgoingRadiance(const RadiositySystem& system, NodeId node) const {
    if (!system.hierarchy().IsElement(node)) return clusters_.MaxRadiance(node);
    const std::uint32_t slot = cells_.SlotOf(system.hierarchy(), node);
    return slot == kNoSlot ? 0.0f : max_[slot];
}

double GlossyTransport::DirectionalReflectance(const RadiositySystem& system, NodeId node,
                                               double angular_size) const {
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(node)) return clusters_.Reflectance(node, angular_size);
    const GlossySurface& sd = surfaces_[h.Surface(node)];
    if (sd.resolution == 0) return 0;
    return sd.peak * std::min(1.0, angular_size / sd.lobe_width);
}

Rgb GlossyTransport::DirectionalAlbedo(const RadiositySystem& system, NodeId node) const {
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(node)) return {};
    const GlossySurface& sd = surfaces_[h.Surface(node)];
    return sd.resolution > 0 ? sd.brdf.glossy() : Rgb{};
}

Rgb GlossyTransport::OutgoingRadiance(const RadiositySystem& system, NodeId node,
                                      const Vec3& direction) const {
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(node)) return {};
    const std::uint32_t surface = h.Surface(node);
    const int bin = Bin(surface, direction);
    if (bin < 0) return {};
    const std::uint32_t slot = cells_.SlotOf(h, node);
    if (slot == kNoSlot) return {};
    const NodeId owner = cells_.node(slot);
    if (h.node(owner).IsLeaf() || owner != node) {
        // A leaf's full-grid radiance is what it and its ancestors gathered (pushed down
        // unchanged), exact in every bin: finer than its cells, which its links read.
        Rgb sum;
        for (NodeId a = owner; a != kNoNode && cells_.slot(a) != kNoSlot; a = h.node(a).parent) {
            const float* g = gathered_.data() + offset_[cells_.slot(a)] + std::size_t(bin) * 3;
            sum += Rgb(g[0], g[1], g[2]);
        }
        return sum;
    }
    const float* L = cells_.RadianceAt(slot, surfaces_[surface].table->morton[std::size_t(bin)]);
    return {L[0], L[1], L[2]};
}

Rgb GlossyTransport::Weighted(const RadiositySystem& system, NodeId node,
                              const std::vector<float> BrdfTable::*weights) const {
    const std::uint32_t slot = cells_.SlotOf(system.hierarchy(), node);
    if (slot == kNoSlot) return {};
    const BrdfTable& table = *surfaces_[system.hierarchy().Surface(node)].table;
    return cells_.Integrate(slot, table, table.*weights);
}

Rgb GlossyTransport::AverageRadiance(const RadiositySystem& system, NodeId node) const {
    return Weighted(system, node, &BrdfTable::solid_angle) * float(1 / (2 * kPi));
}

Rgb GlossyTransport::ReflectedRadiosity(const RadiositySystem& system, NodeId node) const {
    return Weighted(system, node, &BrdfTable::projected);
}

std::size_t GlossyTransport::MemoryBytes() const {
    std::size_t bytes = (gathered_.size() + incoming_.size() + max_.size()) * sizeof(float) +
                        offset_.size() * sizeof(std::size_t) + cells_.MemoryBytes();
    for (const auto& t : tables_) bytes += t->MemoryBytes();
    bytes += surfaces_.capacity() * sizeof(GlossySurface);
    bytes += clusters_.MemoryBytes();
    return bytes;
}

}  // namespace wavelux
