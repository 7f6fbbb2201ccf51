// eval/catalogue.h: the simulator's object catalogue and its VLM-like wording.
// A kind (mug, hammer, table) has label synonyms, a size, the colour and material families it
// comes in and distinctive details; an Appearance is one instance's true look; attributes()
// words it the way a vision-language model would on one call: synonyms, colour and material
// variants, paraphrased descriptions, failed calls ("unknown") and occasional wrong colours.
// Every function is deterministic given the Random passed in.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eval/random.h"

namespace lost3dsg::sim {

//! Words for one thing; the first is the canonical one (used in truth.json and when no noise).
using Wording = std::vector<std::string>;

struct ObjectKind {
  Wording labels;                //!< "mug", "cup", "coffee mug"
  Eigen::Vector3d size;          //!< metres, x y z before a random quarter turn
  std::vector<int> colours;      //!< indices into Catalogue::colours
  std::vector<int> materials;    //!< indices into Catalogue::materials
  std::vector<Wording> details;  //!< kind-specific details, each with paraphrases
  bool support = false;          //!< a supporting surface (table, counter, shelf)
};

struct Catalogue {
  std::vector<Wording> colours;          //!< families: {"red", "crimson", "dark red"}
  std::vector<Wording> materials;        //!< families: {"ceramic", "porcelain"}
  std::vector<Wording> generic_details;  //!< details any object may have
  std::vector<ObjectKind> kinds;

  //! Index of the kind whose canonical label is `label`; throws std::out_of_range if none.
  int kind(const std::string& label) const;
};

//! The built-in catalogue (about 30 object kinds, 5 support kinds).
const Catalogue& catalogue();

//! One instance's true look. Details index kind-specific details first, then generic ones.
struct Appearance {
  int kind = 0;
  int colour = 0;
  int colour2 = -1;  //!< a second colour ("red and brown"), -1 if none
  int material = 0;
  std::vector<int> details;
};

//! What the VLM says about an instance in one call.
struct Attributes {
  std::string label;
  std::string color;  //!< "unknown" when the call failed
  std::string material;
  std::string description;
};

//! VLM-like wording rates, each a probability per detection.
struct WordingNoise {
  double synonym_rate = 0.3;        //!< a label synonym instead of the canonical label
  double color_variant_rate = 0.3;  //!< a colour variant (crimson for red)
  double material_variant_rate = 0.3;
  double paraphrase_rate = 0.5;  //!< a paraphrased description instead of the canonical one
  double unknown_rate = 0.05;  //!< the attribute call failed: colour, material, description unknown
  double wrong_color_rate = 0.02;  //!< the colour is from another family
};

//! The canonical wording of an appearance (no noise): what truth.json records.
Attributes canonical_attributes(const Appearance& look);
//! One noisy VLM reply for an appearance.
Attributes vlm_attributes(const Appearance& look, const WordingNoise& noise, Random& random);

//! A random appearance of `kind` with `n_details` distinct details.
Appearance random_appearance(int kind, int n_details, Random& random);
//! A look-alike of `look`: same kind, colours and material, details all different.
Appearance look_alike(const Appearance& look, Random& random);
//! A new member of a look-alike group (`group` not empty): the first member's kind, colours and
//! material, and details none of the members has (fewer when the kind runs out of them).
//! look_alike(look) is look_alike_of_all({look}), draw for draw.
Appearance look_alike_of_all(const std::vector<Appearance>& group, Random& random);

}  // namespace lost3dsg::sim
