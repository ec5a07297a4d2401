# 4Seasons (datasets/four_seasons.py, key four_seasons). Outdoor, car, 30 Hz, 800x400.
# Paper appendix, table "4Seasons": one training recording per scene, "randomly
# selected"; the paper does NOT name the recordings. Set recordings.<scene> to the
# recording_<date> folder you downloaded (the sample in shared/data/real is
# recording_2020-10-07_14-47-51; its scene is not stated there either).
adapter: romeo_harness.datasets.four_seasons:FourSeasons  # the registry key is this file's name
data_root: data/four_seasons  # holds recording_<date>/ folders and calibration/
sequences: [business_campus, old_town, parking_garage, neighborhood, office_loop, city_loop, countryside]
recordings:
  business_campus: null
  old_town: null
  parking_garage: null
  neighborhood: null
  office_loop: null
  city_loop: null
  countryside: null
calibration_dir: null  # null: <recording>/calibration, else <data_root>/calibration
# Neither the paper nor datasets.md gives a 4Seasons convention: DROID's generic rule
# (area ~384x512 keeping aspect: 800x400 -> 627x313, crop to a multiple of 8 -> 624x312).
resize: [627, 313]
crop: {right: 3, bottom: 1}
stride: 1
