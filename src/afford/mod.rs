//! The affordance engine: matches a scene against the ontology for a main object (layers 1 and 2, knowledge) and explains every verdict.
