#pragma once

namespace imp::policy {

/// Whether an objective is to be minimised or maximised.
enum class Goal { minimize, maximize };

}  // namespace imp::policy
