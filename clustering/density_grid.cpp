#include "clustering/density_grid.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "io/atomic_file.h"
#include "scene/scene.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/rng.h"

namespace wavelux {

struct DensityGrid::Impl {
    openvdb::FloatGrid::Ptr grid;
    double voxel = 1;
};

namespace {
void InitializeOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}
}  // namespace

DensityGrid::DensityGrid(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DensityGrid::DensityGrid(DensityGrid&&) noexcept = default;
DensityGrid& DensityGrid::operator=(DensityGrid&&) noexcept = default;
DensityGrid::~DensityGrid() = default;

DensityGrid DensityGrid::Build(const Scene& scene, double voxel_size, Interrupter* interrupter) {
    if (!(voxel_size > 0)) throw SettingsError("density grid voxel size must be positive");
    InitializeOpenVdb();
    auto impl = std::make_unique<Impl>();
    impl->voxel = voxel_size;
    impl->grid = openvdb::FloatGrid::create(0.0f);
    impl->grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel_size));
    impl->grid->setName("density");
    impl->grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto accessor = impl->grid->getAccessor();
    const double voxel_volume = voxel_size * voxel_size * voxel_size;
    const double voxel_area = voxel_size * voxel_size;
    ProgressTask progress(interrupter, "Density grid", scene.surfaces.size());
    for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
        const Surface& s = scene.surfaces[i];
        const int n = std::max(1, int(std::ceil(std::sqrt(4.0 * s.area / voxel_area))));
        const double share = s.area / (double(n) * n) / (4.0 * voxel_volume);
        Rng rng(HashSeed(7, i, 0x64656e73ULL));
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b) {
                const Vec3 p = s.shape.Sample((a + rng.Uniform()) / n,
                                              std::min((b + rng.Uniform()) / n, 0.999999));
                const openvdb::Coord c(int(std::floor(p.x / voxel_size)),
                                       int(std::floor(p.y / voxel_size)),
                                       int(std::floor(p.z / voxel_size)));
                accessor.setValue(c, accessor.getValue(c) + float(share));
            }
        if ((i & 4095) == 0) progress.ThrowIfCancelled();
        progress.Advance();
    }
    return DensityGrid(std::move(impl));
}

double DensityGrid::voxel_size() const {
    return impl_->voxel;
}

std::size_t DensityGrid::active_voxels() const {
    return std::size_t(impl_->grid->activeVoxelCount());
}

double DensityGrid::Extinction(const Vec3& p) const {
    const double v = impl_->voxel;
    const openvdb::Coord c(int(std::floor(p.x / v)), int(std::floor(p.y / v)),
                           int(std::floor(p.z / v)));
    return impl_->grid->getConstAccessor().getValue(c);
}

double DensityGrid::OpticalDepth(const Vec3& a, const Vec3& b) const {
    const double length = Length(b - a);
    if (length <= 0) return 0;
    const int steps = std::max(1, int(std::ceil(4.0 * length / impl_->voxel)));
    const double dl = length / steps;
    auto accessor = impl_->grid->getConstAccessor();
    const double v = impl_->voxel;
    double depth = 0;
    for (int i = 0; i < steps; ++i) {
        const Vec3 p = a + (b - a) * ((i + 0.5) / steps);
        const openvdb::Coord c(int(std::floor(p.x / v)), int(std::floor(p.y / v)),
                               int(std::floor(p.z / v)));
        depth += double(accessor.getValue(c)) * dl;
    }
    return depth;
}

void DensityGrid::WriteVdb(const std::string& path) const {
    AtomicFile out(path);
    try {
        openvdb::io::File file(out.temp_path());
        openvdb::GridPtrVec grids{impl_->grid};
        file.write(grids);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path, std::string("cannot write OpenVDB: ") + e.what());
    }
    out.Commit();
}

}  // namespace wavelux
