// The program's version and the git commit it was built from (written at build time).
#pragma once

namespace runout {

const char* version();   // "0.1.0"
const char* git_hash();  // short commit hash, "-dirty" when the tree had changes; "unknown" outside git

}  // namespace runout
