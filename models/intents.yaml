# The intent vocabulary of the simulated people (see human/vocabulary.py).
#
# Each intent: id, text, group, scope (personal | room), hours [first, last]
# (inclusive), traits (Big-Five affinities: weight per point above 3),
# tags (matched against a profile's hobbies), meal (breakfast|lunch|dinner|snack),
# equivalent (intents the judge accepts in its place), next (intents that
# typically follow it), type1 (>= 3 pick-and-place slots) and type2 (>= 5
# activity slots). Slot fields: objects = object kinds or categories,
# to / at = receptacle kinds, rooms = room id/name substrings (optional).
# Receptacle kinds wardrobe_top and display_case are never used: the robot
# cannot reach them.

# Categories whose members stand in for each other in the judge (any fruit
# serves "bring a fruit", any drinking vessel serves "a drink", any toy a toy).
substitutable_categories: [fruit, drinkware, toys]

intents:
  # ------------------------------------------------------------------ meals
  - id: make_coffee
    text: make a cup of coffee
    group: meal
    scope: personal
    hours: [7, 16]
    traits: {conscientiousness: 0.2, neuroticism: 0.2}
    tags: [coffee]
    next: [read_news, work_at_desk, eat_breakfast]
    type1:
      - {objects: [coffee_can], to: [counter], rooms: [kitchen]}
      - {objects: [mug, tumbler], to: [counter], rooms: [kitchen]}
      - {objects: [pitcher, water_bottle], to: [counter], rooms: [kitchen]}
      - {objects: [sugar_box], to: [counter], rooms: [kitchen]}
    type2:
      - {motion: cook, at: [counter], objects: [coffee_can], rooms: [kitchen]}
      - {motion: stir, at: [counter], objects: [mug, tumbler], rooms: [kitchen]}
      - {motion: drink, at: [table, counter], objects: [sugar_box]}
      - {motion: read, at: [table, sofa], objects: [book, notebook]}
      - {motion: drink, at: [table, sofa, desk], objects: [pitcher, water_bottle, thermos]}
      - {motion: wipe, at: [counter], objects: [sponge, spray_bottle], rooms: [kitchen]}

  - id: prepare_breakfast
    text: prepare breakfast
    group: meal
    scope: personal
    hours: [7, 11]
    meal: breakfast
    traits: {conscientiousness: 0.3}
    tags: [cooking]
    next: [eat_breakfast, wash_dishes]
    type1:
      - {objects: [cereal_box], to: [counter, table], rooms: [kitchen, dining]}
      - {objects: [bowl], to: [counter, table], rooms: [kitchen, dining]}
      - {objects: [fruit], to: [counter, table], rooms: [kitchen, dining]}
      - {objects: [pitcher], to: [counter, table], rooms: [kitchen, dining]}
    type2:
      - {motion: cook, at: [counter], objects: [cereal_box, food], rooms: [kitchen]}
      - {motion: stir, at: [counter], objects: [bowl], rooms: [kitchen]}
      - {motion: cook, at: [counter], objects: [fruit], rooms: [kitchen]}
      - {motion: drink, at: [table, counter], objects: [drinkware]}
      - {motion: eat, at: [table, counter], objects: [plate]}
      - {motion: wipe, at: [table, counter], objects: [napkin, sponge]}

  - id: eat_breakfast
    text: eat breakfast at the table
    group: meal
    scope: personal
    hours: [7, 11]
    meal: breakfast
    traits: {agreeableness: 0.1}
    tags: [cooking]
    next: [wash_dishes, clear_table, morning_hygiene]
    type1:
      - {objects: [bowl, plate], to: [table]}
      - {objects: [mug, tumbler], to: [table]}
      - {objects: [fruit], to: [table]}
      - {objects: [napkin], to: [table]}
    type2:
      - {motion: eat, at: [table], objects: [bowl, plate]}
      - {motion: drink, at: [table], objects: [mug, tumbler]}
      - {motion: eat, at: [table], objects: [fruit]}
      - {motion: wipe, at: [table], objects: [napkin]}
      - {motion: read, at: [table, sofa], objects: [book, phone]}

  - id: prepare_lunch
    text: prepare lunch
    group: meal
    scope: personal
    hours: [11, 14]
    meal: lunch
    traits: {conscientiousness: 0.3, openness: 0.2}
    tags: [cooking]
    next: [eat_lunch, wash_dishes]
    type1:
      - {objects: [tomato_soup_can, tuna_can], to: [counter], rooms: [kitchen]}
      - {objects: [bowl, plate], to: [counter], rooms: [kitchen]}
      - {objects: [spatula], to: [counter], rooms: [kitchen]}
      - {objects: [salt_shaker, mustard_bottle], to: [counter], rooms: [kitchen]}
    type2:
      - {motion: cook, at: [counter], objects: [tomato_soup_can, tuna_can], rooms: [kitchen]}
      - {motion: stir, at: [counter], objects: [spatula], rooms: [kitchen]}
      - {motion: cook, at: [counter], objects: [salt_shaker, mustard_bottle], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [bowl, plate], rooms: [kitchen]}
      - {motion: drink, at: [table, counter], objects: [drinkware]}
      - {motion: wipe, at: [counter], objects: [sponge], rooms: [kitchen]}

  - id: eat_lunch
    text: have lunch
    group: meal
    scope: personal
    hours: [11, 15]
    meal: lunch
    tags: [cooking]
    next: [wash_dishes, nap, clear_table]
    type1:
      - {objects: [plate, bowl], to: [table, coffee_table]}
      - {objects: [drinkware], to: [table, coffee_table]}
      - {objects: [napkin], to: [table, coffee_table]}
      - {objects: [salt_shaker, mustard_bottle], to: [table, coffee_table]}
    type2:
      - {motion: eat, at: [table, coffee_table], objects: [plate, bowl]}
      - {motion: drink, at: [table, coffee_table], objects: [drinkware]}
      - {motion: eat, at: [table, coffee_table], objects: [salt_shaker, mustard_bottle]}
      - {motion: wipe, at: [table, coffee_table], objects: [napkin]}
      - {motion: watch, at: [sofa], objects: [tv_remote, phone]}

  - id: prepare_dinner
    text: cook dinner
    group: meal
    scope: personal
    hours: [16, 20]
    meal: dinner
    traits: {conscientiousness: 0.3, agreeableness: 0.3}
    tags: [cooking]
    next: [eat_dinner, set_table]
    type1:
      - {objects: [tomato_soup_can, tuna_can, food], to: [counter], rooms: [kitchen]}
      - {objects: [spatula], to: [counter], rooms: [kitchen]}
      - {objects: [salt_shaker], to: [counter], rooms: [kitchen]}
      - {objects: [pitcher, bowl], to: [counter], rooms: [kitchen]}
    type2:
      - {motion: cook, at: [counter], objects: [food], rooms: [kitchen]}
      - {motion: stir, at: [counter], objects: [spatula], rooms: [kitchen]}
      - {motion: cook, at: [counter], objects: [salt_shaker], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [fruit], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [bowl, pitcher], rooms: [kitchen]}
      - {motion: drink, at: [counter, table], objects: [wine_glass, drinkware]}

  - id: eat_dinner
    text: have dinner
    group: meal
    scope: personal
    hours: [17, 20]
    meal: dinner
    tags: [cooking]
    next: [wash_dishes, clear_table, watch_tv]
    type1:
      - {objects: [plate, bowl], to: [table]}
      - {objects: [wine_glass, tumbler], to: [table]}
      - {objects: [napkin], to: [table]}
      - {objects: [salt_shaker], to: [table]}
    type2:
      - {motion: eat, at: [table], objects: [plate, bowl]}
      - {motion: drink, at: [table], objects: [wine_glass, tumbler]}
      - {motion: eat, at: [table], objects: [salt_shaker]}
      - {motion: wipe, at: [table], objects: [napkin]}
      - {motion: drink, at: [table, sofa], objects: [pitcher, water_bottle]}

  - id: have_snack
    text: have a snack
    group: meal
    scope: personal
    hours: [10, 20]
    meal: snack
    traits: {conscientiousness: -0.4, neuroticism: 0.3}
    tags: [snacks]
    next: [watch_tv, play_video_games]
    type1:
      - {objects: [chips_can, cracker_box, gelatin_box], to: [coffee_table, table, desk]}
      - {objects: [fruit], to: [coffee_table, table, desk]}
      - {objects: [drinkware], to: [coffee_table, table, desk]}
    type2:
      - {motion: eat, at: [sofa, table, desk], objects: [chips_can, cracker_box, gelatin_box]}
      - {motion: eat, at: [sofa, table, desk], objects: [fruit]}
      - {motion: drink, at: [sofa, table, desk], objects: [drinkware]}
      - {motion: wipe, at: [coffee_table, table, desk], objects: [napkin, tissue_box]}
      - {motion: watch, at: [sofa], objects: [tv_remote, phone]}

  - id: afternoon_tea
    text: have an afternoon cup of tea
    group: meal
    scope: personal
    hours: [14, 18]
    traits: {agreeableness: 0.3, openness: 0.2}
    tags: [tea]
    equivalent: [coffee_break]
    next: [read_book, call_family]
    type1:
      - {objects: [tea_box], to: [counter, table, coffee_table]}
      - {objects: [mug], to: [counter, table, coffee_table]}
      - {objects: [cracker_box, gelatin_box], to: [table, coffee_table]}
      - {objects: [lemon], to: [counter, table, coffee_table]}
    type2:
      - {motion: stir, at: [counter], objects: [tea_box], rooms: [kitchen]}
      - {motion: drink, at: [sofa, table], objects: [mug, tumbler]}
      - {motion: eat, at: [sofa, table], objects: [cracker_box, gelatin_box]}
      - {motion: read, at: [sofa, table], objects: [book]}
      - {motion: wipe, at: [table, coffee_table], objects: [napkin]}

  - id: coffee_break
    text: take a coffee break
    group: meal
    scope: personal
    hours: [10, 17]
    traits: {extroversion: 0.2, neuroticism: 0.2}
    tags: [coffee]
    equivalent: [afternoon_tea]
    next: [work_at_desk, call_family]
    type1:
      - {objects: [coffee_can], to: [counter, table]}
      - {objects: [mug, thermos], to: [counter, table, desk]}
      - {objects: [cracker_box, sugar_box], to: [counter, table]}
    type2:
      - {motion: stir, at: [counter], objects: [coffee_can], rooms: [kitchen]}
      - {motion: drink, at: [desk, table, sofa], objects: [mug, thermos]}
      - {motion: eat, at: [desk, table, sofa], objects: [cracker_box, sugar_box]}
      - {motion: call, at: [sofa, desk], objects: [phone]}
      - {motion: wipe, at: [desk, table], objects: [napkin, tissue_box]}

  - id: bake_treats
    text: bake some treats
    group: meal
    scope: personal
    hours: [10, 18]
    traits: {openness: 0.5, agreeableness: 0.4}
    tags: [baking, cooking]
    next: [afternoon_tea, wash_dishes, host_guests]
    type1:
      - {objects: [sugar_box], to: [counter], rooms: [kitchen]}
      - {objects: [bowl], to: [counter], rooms: [kitchen]}
      - {objects: [spatula], to: [counter], rooms: [kitchen]}
      - {objects: [gelatin_box, lemon], to: [counter], rooms: [kitchen]}
    type2:
      - {motion: stir, at: [counter], objects: [bowl], rooms: [kitchen]}
      - {motion: cook, at: [counter], objects: [sugar_box], rooms: [kitchen]}
      - {motion: stir, at: [counter], objects: [spatula], rooms: [kitchen]}
      - {motion: cook, at: [counter], objects: [gelatin_box, lemon], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [dish_soap, sponge], rooms: [kitchen]}

  - id: make_smoothie
    text: make a fruit smoothie
    group: meal
    scope: personal
    hours: [9, 17]
    meal: snack
    traits: {openness: 0.3, conscientiousness: 0.3}
    tags: [fitness, wellness]
    next: [work_at_desk, stretch_break]
    type1:
      - {objects: [banana], to: [counter], rooms: [kitchen]}
      - {objects: [orange, apple, pear], to: [counter], rooms: [kitchen]}
      - {objects: [pitcher], to: [counter], rooms: [kitchen]}
      - {objects: [tumbler, mug], to: [counter], rooms: [kitchen]}
    type2:
      - {motion: cook, at: [counter], objects: [banana], rooms: [kitchen]}
      - {motion: cook, at: [counter], objects: [orange, apple, pear], rooms: [kitchen]}
      - {motion: stir, at: [counter], objects: [pitcher], rooms: [kitchen]}
      - {motion: drink, at: [table, counter, sofa], objects: [tumbler, mug]}
      - {motion: wash, at: [sink], objects: [sponge, dish_soap], rooms: [kitchen]}

  - id: set_table
    text: set the dining table
    group: chores
    scope: room
    hours: [11, 20]
    traits: {conscientiousness: 0.5, agreeableness: 0.4}
    tags: [hosting, tidying]
    next: [eat_dinner, eat_lunch, host_guests]
    type1:
      - {objects: [plate], to: [table]}
      - {objects: [wine_glass, tumbler], to: [table]}
      - {objects: [napkin], to: [table]}
      - {objects: [salt_shaker], to: [table]}
      - {objects: [pitcher], to: [table]}
    type2:
      - {motion: wipe, at: [table], objects: [sponge, spray_bottle]}
      - {motion: fold, at: [table], objects: [napkin]}
      - {motion: sit, at: [table], objects: [plate]}
      - {motion: drink, at: [table], objects: [wine_glass, tumbler]}
      - {motion: eat, at: [table], objects: [salt_shaker, pitcher]}

  - id: clear_table
    text: clear the table after the meal
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.6}
    tags: [tidying]
    next: [wash_dishes, clean_kitchen]
    type1:
      - {objects: [plate, bowl], to: [sink, counter], rooms: [kitchen]}
      - {objects: [drinkware], to: [sink, counter], rooms: [kitchen]}
      - {objects: [salt_shaker, mustard_bottle], to: [cabinet, shelf, counter], rooms: [kitchen]}
      - {objects: [napkin], to: [counter, cabinet], rooms: [kitchen]}
    type2:
      - {motion: wipe, at: [table], objects: [sponge, spray_bottle]}
      - {motion: wash, at: [sink], objects: [dish_soap], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [plate, bowl], rooms: [kitchen]}
      - {motion: wipe, at: [counter], objects: [scrub_brush], rooms: [kitchen]}
      - {motion: fold, at: [counter, table], objects: [napkin, towel]}

  # --------------------------------------------------------------- hygiene
  - id: morning_hygiene
    text: freshen up in the bathroom
    group: hygiene
    scope: personal
    hours: [7, 11]
    traits: {conscientiousness: 0.4}
    tags: [morning, wellness]
    next: [prepare_breakfast, make_coffee, skincare_routine]
    type1:
      - {objects: [towel], to: [bathroom_counter], rooms: [bath]}
      - {objects: [tumbler, mug], to: [bathroom_counter], rooms: [bath]}
      - {objects: [lotion], to: [bathroom_counter], rooms: [bath]}
      - {objects: [tissue_box], to: [bathroom_counter], rooms: [bath]}
      - {objects: [toothpaste, toothbrush_cup], to: [sink, bathroom_counter], rooms: [bath]}
    type2:
      - {motion: brush_teeth, at: [bathroom_counter, sink], objects: [tumbler, toothbrush_cup], rooms: [bath]}
      - {motion: wash, at: [bathroom_counter, sink], objects: [towel], rooms: [bath]}
      - {motion: groom, at: [bathroom_counter, sink], objects: [lotion], rooms: [bath]}
      - {motion: groom, at: [bathroom_counter, sink], objects: [tissue_box], rooms: [bath]}
      - {motion: sit, at: [bed], objects: [socks]}
  - id: take_shower
    text: take a shower
    group: hygiene
    scope: personal
    hours: [9, 20]
    traits: {conscientiousness: 0.3}
    tags: [fitness, wellness]
    next: [skincare_routine, do_laundry]
    type1:
      - {objects: [towel], to: [bathroom_counter], rooms: [bath]}
      - {objects: [shampoo, soap_bar], to: [bathroom_counter, shelf], rooms: [bath]}
      - {objects: [lotion], to: [bathroom_counter], rooms: [bath]}
      - {objects: [socks], to: [bed, dresser], rooms: [bed]}
    type2:
      - {motion: wash, at: [bathroom_counter, sink], objects: [towel], rooms: [bath]}
      - {motion: groom, at: [bathroom_counter, sink], objects: [lotion], rooms: [bath]}
      - {motion: wash, at: [bathroom_counter, sink], objects: [shampoo, soap_bar], rooms: [bath]}
      - {motion: fold, at: [bed, dresser], objects: [socks]}
      - {motion: drink, at: [bed, nightstand, sofa], objects: [water_bottle, tumbler]}
  - id: skincare_routine
    text: do my skincare routine
    group: hygiene
    scope: personal
    hours: [9, 20]
    traits: {neuroticism: 0.4, openness: 0.2}
    tags: [wellness]
    next: [read_book, evening_wind_down]
    type1:
      - {objects: [lotion], to: [bathroom_counter, nightstand, dresser]}
      - {objects: [tissue_box], to: [bathroom_counter, nightstand, counter]}
      - {objects: [towel], to: [bathroom_counter, nightstand, counter]}
    type2:
      - {motion: groom, at: [bathroom_counter, sink], objects: [lotion]}
      - {motion: wash, at: [sink, bathroom_counter], objects: [soap_bar]}
      - {motion: groom, at: [bathroom_counter, nightstand], objects: [tissue_box]}
      - {motion: groom, at: [sink, bathroom_counter], objects: [towel]}
      - {motion: drink, at: [bed, nightstand, sofa], objects: [water_bottle, tumbler]}

  - id: take_medication
    text: take my medication
    group: hygiene
    scope: personal
    hours: [9, 20]
    traits: {neuroticism: 0.5, conscientiousness: 0.4}
    tags: [health]
    next: [nap, read_book]
    type1:
      - {objects: [pill_bottle], to: [table, counter, nightstand]}
      - {objects: [water_bottle, tumbler], to: [table, counter, nightstand]}
      - {objects: [notebook], to: [table, counter, nightstand]}
    type2:
      - {motion: drink, at: [table, counter], objects: [pill_bottle]}
      - {motion: drink, at: [table, counter, nightstand], objects: [water_bottle, tumbler]}
      - {motion: write, at: [table, desk], objects: [notebook, marker]}
      - {motion: eat, at: [table, counter], objects: [cracker_box, fruit]}
      - {motion: rest, at: [sofa, bed], objects: [tissue_box, plush_toy]}

  - id: evening_hygiene
    text: get ready for bed in the bathroom
    group: hygiene
    scope: personal
    hours: [18, 20]
    traits: {conscientiousness: 0.4}
    tags: [wellness]
    next: [evening_wind_down, read_in_bed]
    type1:
      - {objects: [towel], to: [bathroom_counter], rooms: [bath]}
      - {objects: [lotion], to: [bathroom_counter, nightstand]}
      - {objects: [tumbler, water_bottle], to: [nightstand, bathroom_counter]}
      - {objects: [tissue_box], to: [nightstand, bathroom_counter]}
    type2:
      - {motion: brush_teeth, at: [bathroom_counter, sink], objects: [tumbler, toothbrush_cup], rooms: [bath]}
      - {motion: wash, at: [bathroom_counter, sink], objects: [towel], rooms: [bath]}
      - {motion: groom, at: [bathroom_counter, nightstand], objects: [lotion]}
      - {motion: rest, at: [bed], objects: [tissue_box, plush_toy]}
      - {motion: drink, at: [bed, nightstand], objects: [water_bottle, pill_bottle]}
  # -------------------------------------------------------------- exercise
  - id: morning_workout
    text: do a home workout
    group: exercise
    scope: personal
    hours: [7, 19]
    traits: {conscientiousness: 0.6, extroversion: 0.4, neuroticism: -0.3}
    tags: [fitness, morning]
    next: [take_shower, make_smoothie]
    type1:
      - {objects: [water_bottle], to: [coffee_table, table, shelf, desk]}
      - {objects: [towel], to: [sofa, coffee_table, table, bed]}
      - {objects: [speaker, phone], to: [coffee_table, shelf, table, desk]}
    type2:
      - {motion: exercise, at: [sofa, coffee_table, bed], objects: [towel]}
      - {motion: drink, at: [coffee_table, table, counter], objects: [water_bottle]}
      - {motion: exercise, at: [sofa, coffee_table, bed], objects: [speaker, phone]}
      - {motion: stretch, at: [sofa, bed], objects: [tennis_ball]}
      - {motion: eat, at: [table, counter], objects: [banana, apple]}

  - id: yoga_session
    text: do a yoga session
    group: exercise
    scope: personal
    hours: [7, 20]
    traits: {openness: 0.5, neuroticism: -0.2, conscientiousness: 0.2}
    tags: [yoga, wellness, fitness]
    next: [make_smoothie, take_shower, meditate]
    type1:
      - {objects: [towel], to: [bed, sofa, coffee_table]}
      - {objects: [speaker], to: [nightstand, shelf, coffee_table, desk]}
      - {objects: [water_bottle, tumbler], to: [nightstand, coffee_table, table]}
    type2:
      - {motion: stretch, at: [bed, sofa], objects: [towel]}
      - {motion: exercise, at: [bed, sofa], objects: [speaker]}
      - {motion: drink, at: [nightstand, coffee_table, table], objects: [water_bottle, tumbler]}
      - {motion: stretch, at: [bed, sofa], objects: [tennis_ball]}
      - {motion: rest, at: [bed, sofa], objects: [phone]}

  - id: meditate
    text: meditate and breathe
    group: rest
    scope: personal
    hours: [7, 20]
    traits: {openness: 0.4, neuroticism: 0.3, extroversion: -0.3}
    tags: [wellness, yoga]
    next: [read_book, journal_writing]
    type1:
      - {objects: [speaker, phone], to: [nightstand, coffee_table, shelf]}
      - {objects: [towel], to: [bed, sofa]}
      - {objects: [tea_box, mug], to: [nightstand, coffee_table]}
    type2:
      - {motion: sit, at: [bed, sofa], objects: [speaker, phone]}
      - {motion: rest, at: [bed, sofa], objects: [towel]}
      - {motion: drink, at: [nightstand, coffee_table, table], objects: [mug, tumbler]}
      - {motion: stretch, at: [bed, sofa], objects: [plush_toy]}
      - {motion: write, at: [desk, table], objects: [notebook]}

  - id: stretch_break
    text: take a short stretching break
    group: exercise
    scope: personal
    hours: [10, 19]
    traits: {conscientiousness: 0.3, neuroticism: -0.2}
    tags: [fitness, work]
    next: [work_at_desk, coffee_break]
    type1:
      - {objects: [water_bottle, tumbler], to: [desk, table, coffee_table]}
      - {objects: [tennis_ball], to: [desk, sofa, coffee_table]}
      - {objects: [towel], to: [sofa, bed, desk]}
    type2:
      - {motion: stretch, at: [sofa, bed, desk], objects: [tennis_ball]}
      - {motion: drink, at: [desk, table], objects: [water_bottle, tumbler]}
      - {motion: stretch, at: [sofa, bed], objects: [towel]}
      - {motion: exercise, at: [sofa, coffee_table], objects: [speaker, phone]}
      - {motion: eat, at: [table, counter, desk], objects: [fruit]}

  - id: play_catch
    text: play ball games to stay active
    group: exercise
    scope: personal
    hours: [10, 19]
    traits: {extroversion: 0.7, openness: 0.2, conscientiousness: -0.2}
    tags: [fitness, kids, games]
    next: [have_snack, take_shower]
    type1:
      - {objects: [tennis_ball], to: [coffee_table, sofa, table]}
      - {objects: [water_bottle], to: [coffee_table, table]}
      - {objects: [towel], to: [sofa, coffee_table]}
    type2:
      - {motion: play, at: [sofa, coffee_table], objects: [tennis_ball]}
      - {motion: drink, at: [coffee_table, table], objects: [water_bottle]}
      - {motion: rest, at: [sofa], objects: [towel]}
      - {motion: play, at: [sofa, coffee_table], objects: [toy_car, toy_block]}
      - {motion: eat, at: [table, coffee_table], objects: [banana, apple, orange]}

  # --------------------------------------------------------------- leisure
  - id: read_book
    text: read a book
    group: leisure
    scope: personal
    hours: [9, 20]
    traits: {openness: 0.8, extroversion: -0.4}
    tags: [reading]
    equivalent: [read_in_bed]
    next: [afternoon_tea, nap, journal_writing]
    type1:
      - {objects: [book], to: [coffee_table, sofa, nightstand, side_table]}
      - {objects: [mug, tumbler], to: [coffee_table, nightstand, side_table]}
      - {objects: [tissue_box, notebook], to: [coffee_table, nightstand, side_table]}
    type2:
      - {motion: read, at: [sofa, bed], objects: [book]}
      - {motion: drink, at: [sofa, coffee_table, nightstand], objects: [mug, tumbler]}
      - {motion: write, at: [desk, table, coffee_table], objects: [notebook, marker]}
      - {motion: eat, at: [sofa, table], objects: [fruit, cracker_box]}
      - {motion: rest, at: [sofa, bed], objects: [plush_toy, towel]}

  - id: read_in_bed
    text: read in bed before resting
    group: leisure
    scope: personal
    hours: [13, 20]
    traits: {openness: 0.6, extroversion: -0.5}
    tags: [reading]
    equivalent: [read_book]
    next: [nap, evening_wind_down]
    type1:
      - {objects: [book], to: [nightstand, bed]}
      - {objects: [water_bottle, tumbler], to: [nightstand]}
      - {objects: [tissue_box, lotion], to: [nightstand]}
    type2:
      - {motion: read, at: [bed], objects: [book]}
      - {motion: drink, at: [bed, nightstand], objects: [water_bottle, tumbler]}
      - {motion: groom, at: [bed, nightstand], objects: [lotion, tissue_box]}
      - {motion: rest, at: [bed], objects: [plush_toy]}
      - {motion: call, at: [bed], objects: [phone]}

  - id: read_news
    text: catch up on the news
    group: leisure
    scope: personal
    hours: [7, 13]
    traits: {conscientiousness: 0.4, openness: 0.3}
    tags: [reading, morning]
    next: [work_at_desk, morning_hygiene]
    type1:
      - {objects: [phone, power_bank], to: [table, coffee_table, desk]}
      - {objects: [mug, thermos], to: [table, coffee_table, desk]}
      - {objects: [notebook], to: [table, coffee_table, desk]}
    type2:
      - {motion: read, at: [table, sofa, desk], objects: [phone]}
      - {motion: drink, at: [table, sofa, desk], objects: [mug, thermos]}
      - {motion: write, at: [table, desk], objects: [notebook, marker]}
      - {motion: eat, at: [table], objects: [fruit, cereal_box]}
      - {motion: read, at: [sofa, table], objects: [book]}

  - id: watch_tv
    text: watch TV on the sofa
    group: leisure
    scope: personal
    hours: [11, 20]
    traits: {openness: -0.3, conscientiousness: -0.3, extroversion: 0.1}
    tags: [tv]
    equivalent: [watch_movie]
    next: [have_snack, nap, evening_wind_down]
    type1:
      - {objects: [tv_remote], to: [coffee_table, sofa, side_table]}
      - {objects: [chips_can, cracker_box], to: [coffee_table, side_table]}
      - {objects: [drinkware], to: [coffee_table, side_table]}
    type2:
      - {motion: watch, at: [sofa], objects: [tv_remote]}
      - {motion: eat, at: [sofa, coffee_table], objects: [chips_can, cracker_box]}
      - {motion: drink, at: [sofa, coffee_table], objects: [drinkware]}
      - {motion: rest, at: [sofa], objects: [plush_toy, towel]}
      - {motion: call, at: [sofa], objects: [phone]}

  - id: watch_movie
    text: watch a movie
    group: leisure
    scope: personal
    hours: [14, 20]
    traits: {openness: 0.2, extroversion: 0.2}
    tags: [movies, tv]
    equivalent: [watch_tv]
    next: [evening_wind_down, clean_kitchen]
    type1:
      - {objects: [tv_remote], to: [coffee_table, sofa]}
      - {objects: [chips_can, gelatin_box], to: [coffee_table]}
      - {objects: [wine_glass, tumbler], to: [coffee_table]}
      - {objects: [tissue_box], to: [coffee_table, side_table]}
    type2:
      - {motion: watch, at: [sofa], objects: [tv_remote]}
      - {motion: eat, at: [sofa, coffee_table], objects: [chips_can, gelatin_box]}
      - {motion: drink, at: [sofa, coffee_table], objects: [wine_glass, tumbler]}
      - {motion: rest, at: [sofa], objects: [tissue_box]}
      - {motion: sit, at: [sofa], objects: [plush_toy, speaker]}

  - id: play_video_games
    text: play video games
    group: leisure
    scope: personal
    hours: [12, 20]
    traits: {conscientiousness: -0.5, openness: 0.3, extroversion: 0.2}
    tags: [gaming]
    next: [have_snack, watch_tv]
    type1:
      - {objects: [game_controller], to: [coffee_table, sofa, desk]}
      - {objects: [power_bank], to: [coffee_table, desk, side_table]}
      - {objects: [chips_can, drinkware], to: [coffee_table, desk]}
    type2:
      - {motion: play, at: [sofa, desk], objects: [game_controller]}
      - {motion: play, at: [sofa, desk], objects: [power_bank]}
      - {motion: eat, at: [sofa, desk], objects: [chips_can]}
      - {motion: drink, at: [sofa, desk, coffee_table], objects: [drinkware]}
      - {motion: watch, at: [sofa], objects: [tv_remote]}

  - id: listen_music
    text: listen to some music
    group: leisure
    scope: personal
    hours: [9, 20]
    traits: {openness: 0.6, extroversion: 0.3}
    tags: [music]
    next: [read_book, bake_treats]
    type1:
      - {objects: [speaker], to: [coffee_table, shelf, desk, side_table]}
      - {objects: [phone], to: [coffee_table, sofa, desk]}
      - {objects: [drinkware], to: [coffee_table, desk, side_table]}
    type2:
      - {motion: sit, at: [sofa, bed], objects: [speaker]}
      - {motion: call, at: [sofa, bed, desk], objects: [phone]}
      - {motion: drink, at: [sofa, coffee_table, desk], objects: [drinkware]}
      - {motion: write, at: [desk, table], objects: [notebook, marker]}
      - {motion: rest, at: [sofa, bed], objects: [plush_toy, power_bank]}

  - id: solve_puzzle
    text: solve a puzzle
    group: leisure
    scope: personal
    hours: [10, 20]
    traits: {openness: 0.7, conscientiousness: 0.3, extroversion: -0.3}
    tags: [puzzles, games]
    next: [afternoon_tea, read_book]
    type1:
      - {objects: [rubiks_cube], to: [desk, table, coffee_table]}
      - {objects: [notebook, marker], to: [desk, table, coffee_table]}
      - {objects: [mug, tumbler], to: [desk, table, coffee_table]}
    type2:
      - {motion: play, at: [desk, table, sofa], objects: [rubiks_cube]}
      - {motion: write, at: [desk, table], objects: [notebook]}
      - {motion: write, at: [desk, table], objects: [marker, pen_cup]}
      - {motion: drink, at: [desk, table, sofa], objects: [mug, tumbler]}
      - {motion: eat, at: [desk, table, sofa], objects: [fruit]}

  - id: journal_writing
    text: write in my journal
    group: leisure
    scope: personal
    hours: [9, 20]
    traits: {openness: 0.6, neuroticism: 0.4, extroversion: -0.3}
    tags: [writing]
    next: [read_book, evening_wind_down]
    type1:
      - {objects: [notebook], to: [desk, table, nightstand]}
      - {objects: [marker, pen_cup], to: [desk, table, nightstand]}
      - {objects: [mug, tumbler], to: [desk, table, nightstand]}
    type2:
      - {motion: write, at: [desk, table], objects: [notebook]}
      - {motion: write, at: [desk, table], objects: [marker, pen_cup]}
      - {motion: drink, at: [desk, table], objects: [mug, tumbler]}
      - {motion: read, at: [bed, sofa], objects: [book]}
      - {motion: rest, at: [bed, sofa], objects: [plush_toy, tissue_box]}

  - id: play_with_kids
    text: play with the kids
    group: social
    scope: personal
    hours: [10, 19]
    traits: {agreeableness: 0.7, extroversion: 0.6}
    tags: [kids, family, games]
    next: [organise_toys, have_snack]
    type1:
      - {objects: [toy_block], to: [coffee_table, table, bed]}
      - {objects: [toy_car, plush_toy], to: [coffee_table, table, bed]}
      - {objects: [tennis_ball, rubiks_cube], to: [coffee_table, table, bed]}
    type2:
      - {motion: play, at: [sofa, coffee_table, bed], objects: [toy_block]}
      - {motion: play, at: [sofa, coffee_table, bed], objects: [toy_car]}
      - {motion: play, at: [sofa, bed], objects: [plush_toy]}
      - {motion: play, at: [sofa, coffee_table], objects: [tennis_ball, rubiks_cube]}
      - {motion: eat, at: [table, sofa], objects: [fruit]}

  # ------------------------------------------------------------------ work
  - id: work_at_desk
    text: focus on work at my desk
    group: work
    scope: personal
    hours: [8, 18]
    traits: {conscientiousness: 0.8, openness: 0.1}
    tags: [work]
    next: [coffee_break, stretch_break, video_call]
    type1:
      - {objects: [notebook], to: [desk, table]}
      - {objects: [mug, thermos, tumbler], to: [desk, table]}
      - {objects: [power_bank, phone], to: [desk, table]}
      - {objects: [pen_cup, marker, stapler], to: [desk, table]}
    type2:
      - {motion: type, at: [desk, table], objects: [power_bank]}
      - {motion: write, at: [desk, table], objects: [notebook]}
      - {motion: drink, at: [desk, table], objects: [mug, thermos, tumbler]}
      - {motion: write, at: [desk, table], objects: [pen_cup, marker, stapler]}
      - {motion: call, at: [desk, sofa], objects: [phone]}

  - id: video_call
    text: join a video call
    group: work
    scope: personal
    hours: [9, 18]
    traits: {extroversion: 0.6, conscientiousness: 0.3}
    tags: [work, socialising]
    next: [work_at_desk, coffee_break]
    type1:
      - {objects: [phone], to: [desk, table]}
      - {objects: [water_bottle, mug], to: [desk, table]}
      - {objects: [notebook, marker], to: [desk, table]}
    type2:
      - {motion: call, at: [desk, table], objects: [phone]}
      - {motion: drink, at: [desk, table], objects: [water_bottle, mug]}
      - {motion: write, at: [desk, table], objects: [notebook, marker]}
      - {motion: type, at: [desk, table], objects: [power_bank]}
      - {motion: groom, at: [bathroom_counter, sink], objects: [lotion, towel]}

  - id: study_session
    text: study for my course
    group: work
    scope: personal
    hours: [9, 20]
    traits: {openness: 0.5, conscientiousness: 0.6}
    tags: [study, reading]
    next: [stretch_break, have_snack]
    type1:
      - {objects: [book], to: [desk, table]}
      - {objects: [notebook], to: [desk, table]}
      - {objects: [marker, pen_cup], to: [desk, table]}
      - {objects: [thermos, tumbler], to: [desk, table]}
    type2:
      - {motion: read, at: [desk, table], objects: [book]}
      - {motion: write, at: [desk, table], objects: [notebook]}
      - {motion: write, at: [desk, table], objects: [marker, pen_cup]}
      - {motion: drink, at: [desk, table], objects: [thermos, tumbler]}
      - {motion: type, at: [desk], objects: [power_bank, phone]}

  - id: organise_desk
    text: organise my desk
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.7}
    tags: [work, tidying]
    next: [work_at_desk, study_session]
    type1:
      - {objects: [pen_cup], to: [desk]}
      - {objects: [stapler, marker], to: [desk, shelf, cabinet]}
      - {objects: [notebook, book], to: [shelf, desk]}
      - {objects: [drinkware], to: [counter, sink], rooms: [kitchen]}
    type2:
      - {motion: wipe, at: [desk], objects: [spray_bottle, sponge]}
      - {motion: write, at: [desk], objects: [pen_cup]}
      - {motion: fold, at: [desk], objects: [notebook]}
      - {motion: wipe, at: [desk], objects: [tissue_box]}
      - {motion: sit, at: [desk], objects: [stapler, marker]}

  - id: pay_bills
    text: sort out the household bills
    group: work
    scope: personal
    hours: [10, 20]
    traits: {conscientiousness: 0.7, neuroticism: 0.3}
    tags: [work]
    next: [coffee_break, call_family]
    type1:
      - {objects: [notebook], to: [desk, table]}
      - {objects: [marker, pen_cup], to: [desk, table]}
      - {objects: [phone], to: [desk, table]}
    type2:
      - {motion: write, at: [desk, table], objects: [notebook]}
      - {motion: write, at: [desk, table], objects: [marker, pen_cup]}
      - {motion: call, at: [desk, table], objects: [phone]}
      - {motion: drink, at: [desk, table], objects: [mug, tumbler]}
      - {motion: type, at: [desk, table], objects: [stapler, power_bank]}

  # ---------------------------------------------------------------- chores
  - id: tidy_living_room
    text: tidy up the living room
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.8, agreeableness: 0.2}
    tags: [tidying]
    equivalent: [declutter_living_room]
    next: [relax_on_sofa, read_book]
    type1:
      - {objects: [tv_remote, game_controller], to: [coffee_table, tv_stand, shelf]}
      - {objects: [book], to: [shelf]}
      - {objects: [drinkware], to: [sink, counter], rooms: [kitchen]}
      - {objects: [toys], to: [shelf, cabinet]}
    type2:
      - {motion: wipe, at: [coffee_table], objects: [spray_bottle, sponge]}
      - {motion: fold, at: [sofa], objects: [towel, socks]}
      - {motion: sit, at: [sofa], objects: [tv_remote, game_controller]}
      - {motion: wipe, at: [shelf, coffee_table], objects: [tissue_box, napkin]}
      - {motion: fold, at: [sofa, coffee_table], objects: [book]}

  - id: declutter_living_room
    text: put away the clutter in the living room
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.6, neuroticism: 0.3}
    tags: [tidying]
    equivalent: [tidy_living_room]
    next: [relax_on_sofa, wash_dishes]
    type1:
      - {objects: [toys], to: [shelf, cabinet]}
      - {objects: [drinkware], to: [sink, counter], rooms: [kitchen]}
      - {objects: [socks, towel], to: [dresser, bed, cabinet, shelf], rooms: [bed]}
    type2:
      - {motion: fold, at: [sofa], objects: [socks, towel]}
      - {motion: wipe, at: [coffee_table], objects: [sponge, spray_bottle]}
      - {motion: sit, at: [sofa], objects: [toys]}
      - {motion: wash, at: [sink], objects: [drinkware], rooms: [kitchen]}
      - {motion: wipe, at: [shelf, coffee_table], objects: [tissue_box]}

  - id: wash_dishes
    text: wash the dishes
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.6, agreeableness: 0.3}
    tags: [cleaning]
    next: [clean_kitchen, relax_on_sofa]
    type1:
      - {objects: [plate, bowl], to: [sink], rooms: [kitchen]}
      - {objects: [drinkware], to: [sink], rooms: [kitchen]}
      - {objects: [dish_soap, sponge], to: [sink, counter], rooms: [kitchen]}
      - {objects: [spatula, pitcher], to: [sink], rooms: [kitchen]}
    type2:
      - {motion: wash, at: [sink], objects: [dish_soap], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [sponge, scrub_brush], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [plate, bowl], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [drinkware], rooms: [kitchen]}
      - {motion: fold, at: [counter], objects: [towel, napkin], rooms: [kitchen]}

  - id: clean_kitchen
    text: clean the kitchen
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.8}
    tags: [cleaning]
    next: [relax_on_sofa, have_snack]
    type1:
      - {objects: [spray_bottle, bleach_cleanser], to: [counter], rooms: [kitchen]}
      - {objects: [sponge, scrub_brush], to: [counter, sink], rooms: [kitchen]}
      - {objects: [food], to: [cabinet, shelf], rooms: [kitchen]}
      - {objects: [kitchenware], to: [cabinet, shelf], rooms: [kitchen]}
    type2:
      - {motion: wipe, at: [counter], objects: [spray_bottle, bleach_cleanser], rooms: [kitchen]}
      - {motion: wipe, at: [table, counter], objects: [sponge]}
      - {motion: wash, at: [sink], objects: [scrub_brush, dish_soap], rooms: [kitchen]}
      - {motion: wipe, at: [counter], objects: [towel, napkin], rooms: [kitchen]}
      - {motion: wash, at: [sink], objects: [kitchenware], rooms: [kitchen]}

  - id: clean_bathroom
    text: clean the bathroom
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.7}
    tags: [cleaning]
    next: [take_shower, do_laundry]
    type1:
      - {objects: [bleach_cleanser, spray_bottle], to: [bathroom_counter, sink], rooms: [bath]}
      - {objects: [scrub_brush, sponge], to: [bathroom_counter, sink], rooms: [bath]}
      - {objects: [toiletries], to: [cabinet, shelf, bathroom_counter], rooms: [bath]}
    type2:
      - {motion: wipe, at: [bathroom_counter, sink], objects: [bleach_cleanser, spray_bottle]}
      - {motion: wash, at: [sink, bathroom_counter], objects: [scrub_brush, sponge]}
      - {motion: wipe, at: [bathroom_counter, sink], objects: [towel]}
      - {motion: groom, at: [bathroom_counter, sink], objects: [soap_bar, shampoo]}
      - {motion: wipe, at: [bathroom_counter, sink], objects: [tissue_box]}

  - id: do_laundry
    text: do the laundry
    group: chores
    scope: personal
    hours: [9, 20]
    traits: {conscientiousness: 0.6}
    tags: [cleaning, tidying]
    next: [make_bed, tidy_bedroom]
    type1:
      - {objects: [socks], to: [washing_machine, dresser, bed]}
      - {objects: [towel], to: [washing_machine, dresser, bed]}
      - {objects: [napkin], to: [cabinet, counter, shelf]}
    type2:
      - {motion: fold, at: [bed, sofa], objects: [socks]}
      - {motion: fold, at: [bed, sofa], objects: [towel]}
      - {motion: fold, at: [table, bed], objects: [napkin]}
      - {motion: wash, at: [washing_machine, sink], objects: [dish_soap, soap_bar, shampoo]}
      - {motion: call, at: [sofa, bed], objects: [phone, speaker]}

  - id: make_bed
    text: make the bed and tidy the nightstand
    group: chores
    scope: room
    hours: [7, 13]
    traits: {conscientiousness: 0.7}
    tags: [tidying, morning]
    next: [morning_hygiene, tidy_bedroom]
    type1:
      - {objects: [plush_toy], to: [bed]}
      - {objects: [book], to: [nightstand, shelf]}
      - {objects: [drinkware], to: [counter, sink], rooms: [kitchen]}
      - {objects: [tissue_box], to: [nightstand]}
    type2:
      - {motion: fold, at: [bed], objects: [towel, socks]}
      - {motion: sit, at: [bed], objects: [plush_toy]}
      - {motion: wipe, at: [nightstand], objects: [tissue_box, spray_bottle]}
      - {motion: fold, at: [bed], objects: [book]}
      - {motion: drink, at: [nightstand, bed], objects: [water_bottle, tumbler]}

  - id: tidy_bedroom
    text: tidy up the bedroom
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.6, neuroticism: 0.2}
    tags: [tidying]
    next: [read_in_bed, do_laundry]
    type1:
      - {objects: [socks, towel], to: [dresser, bed, cabinet, shelf], rooms: [bed]}
      - {objects: [book, notebook], to: [nightstand, shelf], rooms: [bed]}
      - {objects: [drinkware], to: [counter, sink], rooms: [kitchen]}
      - {objects: [electronics], to: [nightstand, desk], rooms: [bed]}
    type2:
      - {motion: fold, at: [bed], objects: [socks, towel]}
      - {motion: wipe, at: [nightstand, desk], objects: [spray_bottle, tissue_box]}
      - {motion: sit, at: [bed], objects: [book, notebook]}
      - {motion: fold, at: [bed], objects: [plush_toy]}
      - {motion: call, at: [bed], objects: [phone, power_bank]}

  - id: restock_pantry
    text: put the groceries away
    group: chores
    scope: room
    hours: [10, 20]
    traits: {conscientiousness: 0.5}
    tags: [cooking, tidying]
    next: [prepare_dinner, have_snack]
    type1:
      - {objects: [cereal_box, cracker_box], to: [cabinet, shelf], rooms: [kitchen]}
      - {objects: [tomato_soup_can, tuna_can, chips_can], to: [cabinet, shelf], rooms: [kitchen]}
      - {objects: [fruit], to: [counter, table], rooms: [kitchen, dining]}
      - {objects: [coffee_can, tea_box, sugar_box], to: [cabinet, shelf], rooms: [kitchen]}
    type2:
      - {motion: fold, at: [counter], objects: [cereal_box, cracker_box], rooms: [kitchen]}
      - {motion: fold, at: [counter], objects: [tomato_soup_can, tuna_can, chips_can]}
      - {motion: wash, at: [sink], objects: [fruit], rooms: [kitchen]}
      - {motion: write, at: [counter, table], objects: [notebook, marker]}
      - {motion: wipe, at: [counter], objects: [sponge, spray_bottle], rooms: [kitchen]}

  - id: organise_toys
    text: put the toys away
    group: chores
    scope: room
    hours: [9, 20]
    traits: {conscientiousness: 0.5, agreeableness: 0.4}
    tags: [kids, tidying]
    next: [read_book, relax_on_sofa]
    type1:
      - {objects: [toy_block], to: [shelf, cabinet]}
      - {objects: [toy_car], to: [shelf, cabinet]}
      - {objects: [plush_toy], to: [bed, shelf]}
      - {objects: [tennis_ball, rubiks_cube], to: [shelf, cabinet]}
    type2:
      - {motion: sit, at: [sofa, bed], objects: [toy_block]}
      - {motion: play, at: [sofa, bed], objects: [toy_car]}
      - {motion: fold, at: [bed, sofa], objects: [plush_toy]}
      - {motion: wipe, at: [coffee_table, table], objects: [sponge, spray_bottle]}
      - {motion: play, at: [sofa, coffee_table], objects: [tennis_ball, rubiks_cube]}

  # ---------------------------------------------------------------- social
  - id: host_guests
    text: welcome guests over
    group: social
    scope: room
    hours: [11, 20]
    traits: {extroversion: 0.9, agreeableness: 0.5}
    tags: [hosting, socialising]
    next: [serve_drinks, wash_dishes]
    type1:
      - {objects: [chips_can, cracker_box], to: [coffee_table, table]}
      - {objects: [wine_glass, tumbler], to: [coffee_table, table]}
      - {objects: [napkin, tissue_box], to: [coffee_table, table]}
      - {objects: [speaker], to: [shelf, coffee_table, tv_stand]}
    type2:
      - {motion: sit, at: [sofa], objects: [chips_can, cracker_box]}
      - {motion: drink, at: [sofa, table], objects: [wine_glass, tumbler]}
      - {motion: wipe, at: [coffee_table, table], objects: [napkin, tissue_box]}
      - {motion: sit, at: [sofa], objects: [speaker]}
      - {motion: eat, at: [table, coffee_table], objects: [fruit]}

  - id: serve_drinks
    text: serve drinks to everyone
    group: social
    scope: room
    hours: [12, 20]
    traits: {extroversion: 0.7, agreeableness: 0.6}
    tags: [hosting, socialising]
    next: [family_game_night, wash_dishes]
    type1:
      - {objects: [pitcher], to: [coffee_table, table]}
      - {objects: [wine_glass], to: [coffee_table, table]}
      - {objects: [tumbler, mug], to: [coffee_table, table]}
      - {objects: [lemon], to: [coffee_table, table, counter]}
    type2:
      - {motion: drink, at: [table, counter], objects: [pitcher]}
      - {motion: drink, at: [sofa, table], objects: [wine_glass]}
      - {motion: drink, at: [sofa, table], objects: [tumbler, mug]}
      - {motion: cook, at: [counter], objects: [lemon], rooms: [kitchen]}
      - {motion: wipe, at: [coffee_table, table], objects: [napkin]}

  - id: call_family
    text: call my family
    group: social
    scope: personal
    hours: [10, 20]
    traits: {agreeableness: 0.8, extroversion: 0.5}
    tags: [family, socialising]
    next: [afternoon_tea, read_book]
    type1:
      - {objects: [phone], to: [sofa, coffee_table, nightstand, desk]}
      - {objects: [power_bank], to: [sofa, coffee_table, nightstand, desk]}
      - {objects: [mug, tumbler], to: [coffee_table, nightstand, desk]}
    type2:
      - {motion: call, at: [sofa, bed, desk], objects: [phone]}
      - {motion: call, at: [sofa, bed, desk], objects: [power_bank]}
      - {motion: drink, at: [sofa, desk, coffee_table], objects: [mug, tumbler]}
      - {motion: write, at: [desk, table], objects: [notebook]}
      - {motion: rest, at: [sofa, bed], objects: [tissue_box, plush_toy]}

  - id: family_game_night
    text: play a board game with the family
    group: social
    scope: room
    hours: [16, 20]
    traits: {extroversion: 0.6, agreeableness: 0.6, openness: 0.2}
    tags: [family, games, kids]
    next: [evening_wind_down, have_snack]
    type1:
      - {objects: [toy_block, rubiks_cube], to: [table, coffee_table]}
      - {objects: [notebook, marker], to: [table, coffee_table]}
      - {objects: [chips_can, cracker_box], to: [table, coffee_table]}
      - {objects: [drinkware], to: [table, coffee_table]}
    type2:
      - {motion: play, at: [table, coffee_table], objects: [toy_block, rubiks_cube]}
      - {motion: write, at: [table, coffee_table], objects: [notebook, marker]}
      - {motion: eat, at: [table, sofa], objects: [chips_can, cracker_box]}
      - {motion: drink, at: [table, sofa], objects: [drinkware]}
      - {motion: play, at: [sofa, table], objects: [toy_car, tennis_ball]}

  # ------------------------------------------------------------------ rest
  - id: nap
    text: take a nap
    group: rest
    scope: personal
    hours: [12, 18]
    traits: {conscientiousness: -0.4, neuroticism: 0.3, extroversion: -0.2}
    tags: [rest]
    next: [make_coffee, afternoon_tea]
    type1:
      - {objects: [plush_toy], to: [bed, sofa]}
      - {objects: [water_bottle, tumbler], to: [nightstand, coffee_table]}
      - {objects: [phone], to: [nightstand, coffee_table]}
    type2:
      - {motion: rest, at: [bed, sofa], objects: [plush_toy]}
      - {motion: drink, at: [bed, sofa, nightstand], objects: [water_bottle, tumbler]}
      - {motion: rest, at: [bed, sofa], objects: [towel]}
      - {motion: call, at: [bed, sofa], objects: [phone]}
      - {motion: groom, at: [bed, nightstand], objects: [tissue_box, lotion]}

  - id: relax_on_sofa
    text: relax on the sofa
    group: rest
    scope: personal
    hours: [10, 20]
    traits: {neuroticism: -0.2, conscientiousness: -0.2}
    tags: [rest, tv]
    next: [watch_tv, listen_music]
    type1:
      - {objects: [plush_toy, towel], to: [sofa]}
      - {objects: [drinkware], to: [coffee_table, side_table]}
      - {objects: [tv_remote, phone], to: [coffee_table, sofa]}
    type2:
      - {motion: rest, at: [sofa], objects: [plush_toy, towel]}
      - {motion: drink, at: [sofa, coffee_table], objects: [drinkware]}
      - {motion: watch, at: [sofa], objects: [tv_remote]}
      - {motion: call, at: [sofa], objects: [phone]}
      - {motion: eat, at: [sofa, coffee_table], objects: [fruit, gelatin_box]}

  - id: evening_wind_down
    text: wind down for the evening
    group: rest
    scope: personal
    hours: [18, 20]
    traits: {neuroticism: 0.2, agreeableness: 0.2}
    tags: [rest, wellness]
    next: [evening_hygiene, read_in_bed]
    type1:
      - {objects: [tea_box, mug], to: [nightstand, coffee_table]}
      - {objects: [book], to: [nightstand, sofa]}
      - {objects: [lotion, tissue_box], to: [nightstand]}
      - {objects: [phone, power_bank], to: [nightstand]}
    type2:
      - {motion: drink, at: [sofa, bed, nightstand], objects: [tea_box, mug]}
      - {motion: read, at: [bed, sofa], objects: [book]}
      - {motion: groom, at: [bed, nightstand], objects: [lotion, tissue_box]}
      - {motion: call, at: [bed, sofa], objects: [phone, power_bank]}
      - {motion: rest, at: [bed, sofa], objects: [plush_toy]}
