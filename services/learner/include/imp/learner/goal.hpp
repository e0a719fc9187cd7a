#pragma once

namespace imp::learn {

/// Whether an objective is to be minimised or maximised.
enum class Goal { minimize, maximize };

}  // namespace imp::learn
