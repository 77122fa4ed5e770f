#include "setting_flags.h"

#include <algorithm>

namespace wavelux::tools {

void SettingFlags::Add(CLI::App& sub, std::initializer_list<std::string_view> keys,
                       std::initializer_list<std::pair<std::string_view, std::string_view>> renamed,
                       const SolveSettings& defaults) {
    defaults_ = defaults;
    for (const SettingSpec& spec : SettingTable()) {
        const bool wanted = keys.size() > 0
                                ? std::find(keys.begin(), keys.end(), spec.key) != keys.end()
                                : spec.scope != SettingScope::Reference;
        if (!wanted) continue;
        std::string name(spec.flag);
        for (const auto& [key, flag] : renamed)
            if (key == spec.key) name = flag;
        flags_.push_back({&spec, name, {}, nullptr});
        Flag& f = flags_.back();
        const char* type = spec.type == SettingType::Real      ? "REAL"
                           : spec.type == SettingType::Integer ? "INT"
                                                               : "NAME";
        f.option =
            sub.add_option(name, f.text, std::string(spec.help) + " [" + spec.RangeText() + "]")
                ->default_str(spec.text(defaults))
                ->type_name(type)
                ->allow_extra_args(false);
    }
}

SolveSettings SettingFlags::Resolve(const Scene* scene) const {
    SolveSettings s = defaults_;
    if (scene) ApplySolverBlock(s, *scene);
    for (const Flag& f : flags_)
        if (f.option->count() > 0) ApplySetting(s, *f.spec, f.text, f.name);
    CheckCombinations(s);
    return s;
}

bool SettingFlags::Given(std::string_view key) const {
    for (const Flag& f : flags_)
        if (f.spec->key == key) return f.option->count() > 0;
    return false;
}

}  // namespace wavelux::tools
