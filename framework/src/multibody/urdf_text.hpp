// Checks of a URDF's text that urdfdom does not make (it keeps no line numbers, and drops an
// element whose number it cannot read with a console message instead of failing). Internal header.
#pragma once

#include <string>

namespace osprey::multibody::detail {

/// The 1-based line of the element `<TAG ... name="NAME"` in `text`, or 0 when there is none.
int line_of(const std::string& text, const std::string& tag, const std::string& name);

/// Throws ModelError "FILE:LINE: link 'NAME': <mass value> must be a finite number, got 'nan'" at
/// the first number of a <mass>, <inertia>, <origin>, <axis> or <limit> element that is not finite
/// (NaN, inf, text), naming the enclosing link or joint.
void check_urdf_numbers(const std::string& text, const std::string& file);

/// Throws ModelError "FILE:LINE: joint 'NAME': ..." when the joints do not make the links a tree: a
/// joint whose parent is its child, a link that is the child of two joints, or joints that form a
/// loop. urdfdom links a child to its parent with owning pointers before it looks for the root, so
/// it would build such a loop and leak it (and the loader would then reject the model anyway).
/// Reads the text with TinyXML, the parser urdfdom itself uses, so both see the same joints; text
/// that TinyXML cannot parse is left to urdfdom's own error.
void check_urdf_tree(const std::string& text, const std::string& file);

}  // namespace osprey::multibody::detail
