// The ripsnav version (`git describe --always --dirty --tags` of the source tree when it was
// built), as summary.json, scenario.resolved.yaml and --version report it.
#pragma once

namespace ripsnav::cli {
const char* version();
}  // namespace ripsnav::cli
