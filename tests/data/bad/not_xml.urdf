this is not XML at all {
  <robot name="x"
    garbage ]]> &&& <<< no closing
