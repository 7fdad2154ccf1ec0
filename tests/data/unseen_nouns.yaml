# Nouns the lexicon does not list, with the category they should resolve to.
#
# Used by tests/perception/test_lexicon.py to measure how well the sentence embedder
# (all-MiniLM-L6-v2) maps words onto the lexicon's categories through
# Lexicon.resolve_noun. None of these words is in the lexicon's synonym or plural lists,
# and none appears in a category's description or context phrases (a test checks
# both): adding them there would make the measurement meaningless.
#
# Compounds whose last word is a category ("cherry tomato", "paper plate") resolve by
# the head-noun rule, not the embedder; they are here because users say them, and the
# test reports the embedder's own accuracy (single words and compounds without a
# category head) separately.
#
# How the numbers in perception/data/lexicon.yaml were set: on a development half of
# the first lists (positives, rare, the first 18 negatives and the hard negatives);
# the other half was written before any tuning, and a second held-out list (marked
# below) was written before the last change of the matching rule and only evaluated.
# Everything is in the test now, so the figures the test prints are no longer
# held-out figures.

# Everyday English words for things of a category (asserted: >= 90 % resolve right).
positives:
  # orange
  tangerine: orange
  clementine: orange
  mandarin: orange
  satsuma: orange
  navel orange: orange
  blood orange: orange
  valencia orange: orange
  seville orange: orange
  # apple
  granny smith: apple
  crab apple: apple
  fuji apple: apple
  gala apple: apple
  russet apple: apple
  # mango
  alphonso mango: mango
  kesar mango: mango
  # tomato
  cherry tomato: tomato
  plum tomato: tomato
  roma tomato: tomato
  beefsteak tomato: tomato
  heirloom tomato: tomato
  grape tomato: tomato
  vine tomato: tomato
  # strawberry
  wild strawberry: strawberry
  garden strawberry: strawberry
  # grape
  concord grape: grape
  table grape: grape
  red globe grape: grape
  # carambola
  starfruit: carambola
  star fruit: carambola
  star-fruit: carambola
  five-pointed star fruit: carambola
  # carrot
  baby carrot: carrot
  carrot stick: carrot
  heirloom carrot: carrot
  carrot root: carrot
  # eggplant
  aubergine: eggplant
  aubergines: eggplant
  japanese eggplant: eggplant
  # pepper
  bell pepper: pepper
  capsicum: pepper
  capsicums: pepper
  chili pepper: pepper
  green pepper: pepper
  jalapeno: pepper
  # banana
  plantain: banana
  plantains: banana
  banana fruit: banana
  # cucumber
  gherkin: cucumber
  gherkins: cucumber
  cuke: cucumber
  pickle: cucumber
  english cucumber: cucumber
  pickling cucumber: cucumber
  # cube
  block: cube
  blocks: cube
  brick: cube
  building block: cube
  toy block: cube
  wooden block: cube
  toy brick: cube
  lego brick: cube
  die: cube
  dice: cube
  cuboid: cube
  wooden cube: cube
  # plate
  dish: plate
  dishes: plate
  saucer: plate
  saucers: plate
  platter: plate
  dinner plate: plate
  side plate: plate
  serving plate: plate
  paper plate: plate
  # bowl
  basin: bowl
  soup bowl: bowl
  cereal bowl: bowl
  mixing bowl: bowl
  salad bowl: bowl
  serving bowl: bowl
  porridge bowl: bowl
  # basket
  hamper: basket
  hampers: basket
  # crate: a rugged box (WordNet) -- since the lexicon has a bin (box) category, that
  # is where it belongs; 'bin' itself became a category word and left this list.
  crate: bin
  wicker basket: basket
  fruit basket: basket
  laundry basket: basket
  picnic basket: basket

  # ---- second held-out list (written before the last change of the matching rule)
  mandarins: orange
  clementines: orange
  blood oranges: orange
  green apple: apple
  cooking apple: apple
  ripe mango: mango
  mango fruit: mango
  cherry tomatoes: tomato
  beef tomato: tomato
  strawberry fruit: strawberry
  seedless grape: grape
  bunch of grapes: grape
  starfruits: carambola
  baby carrots: carrot
  purple eggplant: eggplant
  bell peppers: pepper
  red pepper: pepper
  capsicum pepper: pepper
  plantain banana: banana
  banana bunch: banana
  mini cucumber: cucumber
  cukes: cucumber
  pickles: cucumber
  building blocks: cube
  toy blocks: cube
  wooden blocks: cube
  bricks: cube
  lego: cube
  dinner plates: plate
  platters: plate
  saucer plate: plate
  cereal bowls: bowl
  basins: bowl
  shopping basket: basket
  crates: bin
  wicker hamper: basket

# Specialist words: cultivar names, regional or foreign words, rarer crockery. The
# embedder knows few of them; reported, not held to 90 %.

  # ---- third list: the long-horizon categories (bin, bottle, battery, breads), written
  # before the categories were first measured; nothing was tuned on it
  flask: bottle
  canteen: bottle
  soda bottle: bottle
  power cell: battery
  aa battery: battery
  toast: bread
  baguette: bread
  flatbread: bread
  bagel: bread roll
  kaiser roll: bread roll
  tin loaf: loaf
  storage box: bin
  wastebasket: bin
  cupboard: cabinet
  dresser: cabinet
  nightstand: cabinet
  doorbell: button
  pushbutton: button
  switch: button

  # ---- fourth list: the insert-bricks categories (ring, peg board), written before the
  # categories were first measured; nothing was tuned on it
  hoop: ring
  washer: ring
  torus: ring
  stacking ring: ring
  pegboard: peg board
  stand: peg board
  post: peg board
  rod: peg board

  # ---- fifth list: the external suites' containers (frame, serving tray, pallet, pan),
  # written when the categories were added, before they were measured; nothing was tuned
  # on it ("tray" moved here from the hard negatives: it is a category now)
  picture frame: frame
  tray: serving tray
  platter: serving tray
  skid: pallet
  wooden pallet: pallet
  frypan: pan
  saucepan: pan
  wok: pan

rare:
  bureau: cabinet
  credenza: cabinet
  buzzer: button
  vial: bottle
  carafe: bottle
  accumulator: battery
  pita: bread
  bap: bread roll
  bloomer: loaf
  golden delicious: apple
  pippin: apple
  braeburn: apple
  jaffa: orange
  alphonso: mango
  ataulfo: mango
  muscat: grape
  muscadine: grape
  brinjal: eggplant
  melanzana: eggplant
  paprika: pepper
  pimento: pepper
  pimiento: pepper
  cavendish: banana
  tureen: bowl
  ramekin: bowl
  punnet: basket
  pannier: basket

# Things that are no category here: should resolve to none (the brief's three must;
# the embedder lets a few everyday ones through, see the test).
negatives: [helicopter, laptop, shoe, car, chair, dog, hammer, book, phone, guitar, pencil,
            bicycle, umbrella, television, sock, scissors, keyboard, airplane, truck, monitor,
            boot, toaster, cat, lamp, wrench, pillow, remote control, wallet, sofa, printer,
            clock, backpack, candle,
            # second held-out list
            spaceship, bus, horse, hat, glove, jacket, pen, ruler, screwdriver, drill,
            headphones, camera, watch, sponge, towel, plant, flower, key, bottle cap,
            # third list
            stapler, kettle, padlock, mirror]

# Other fruit, vegetables and kitchen things that look or sound like a category but are
# not one. The embedder maps most of them onto the nearest category (a pear is an
# apple to it); listed to document that, not asserted.
hard_negatives: [lemon, lime, peach, pear, potato, onion, watermelon, pineapple, zucchini,
                 courgette, kumquat, cup, mug, fork, knife, table, spoon, jar, can, cake]
