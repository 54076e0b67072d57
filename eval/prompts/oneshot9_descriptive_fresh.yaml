# A second held-out set of descriptive and alias commands for the one-shot objects (issue #23),
# written on 2026-12-22 before that day's changes to the prompt classifier, and used once, for the
# reported numbers.  By then oneshot9_descriptive.yaml's errors had been read, so that file became
# a development set like oneshot9_descriptive_dev.yaml.  Never trained on: `lfd train prompt` leaves
# any training sentence equal to one of these out.  `unknown`: objects that are NOT registered,
# many of them near misses of registered ones (they must be rejected).
known:
  nut:
    - hand me that hex nut
    - the six-sided nut please
    - i need the part that screws onto the end of the bolt
    - grab the small metal nut
    - pass me the thing that holds the bolt tight
    - could i have the hexagonal nut
    - the little metal hexagon
    - give me a nut for this bolt
    - bring the threaded hex piece
    - pick up the steel hex nut
    - the fastener with six flat sides
  pen:
    - hand me something to write with
    - grab the biro please
    - i need to write my name, pass me the pen
    - the ballpoint, please
    - give me the thing for writing on paper
    - could i have the ink pen
    - fetch me a ballpoint pen
    - something to sign this form with
    - the pen for writing
    - bring me the writing pen
    - pick up the blue biro
  eraser:
    - hand me the rubber
    - i need to rub out this pencil line
    - give me the pencil eraser
    - something to remove pencil marks
    - the india rubber please
    - grab the eraser for pencil
    - could i have the rubber eraser
    - pass the thing that rubs out pencil
    - fetch me something to erase this sketch
    - bring the little rubber block
    - pick up the soft eraser
  screw:
    - hand me a wood screw
    - i need a screw for this hole
    - the small threaded fastener please
    - grab the phillips head screw
    - give me the screw, not the screwdriver
    - could i have the machine screw
    - the pointed metal thing with a spiral thread
    - pass me the slotted screw
    - bring me a screw to fix this board
    - pick up the little screw
    - fetch the threaded pin that goes into wood
  screwdriver:
    - hand me the screwdriver
    - i need a tool to turn this screw
    - the phillips screwdriver please
    - give me something to unscrew this panel
    - grab the flat screwdriver
    - could i have the screw driver
    - the tool that drives screws in
    - pass me the tool for tightening screws
    - bring the driver with the yellow handle
    - pick up the flathead screwdriver
    - something to loosen this screw with
  spoon:
    - hand me a spoon
    - i need something to stir my tea
    - the teaspoon please
    - give me the soup spoon
    - grab something to eat my cereal with
    - could i have the tablespoon
    - the utensil for scooping
    - pass me the dessert spoon
    - bring me a spoon for the sugar
    - pick up the metal teaspoon
    - fetch the thing i eat soup with
  glue_stick:
    - hand me the glue stick
    - i need to stick this paper down
    - the pritt stick please
    - give me the paper glue
    - grab something to glue these pages
    - could i have the gluestick
    - the tube of solid glue
    - pass me the adhesive stick
    - bring me the glue for paper
    - pick up the twist-up glue
    - fetch the stick of glue
  usb_stick:
    - hand me the usb stick
    - i need to save these files on something
    - the flash drive please
    - give me the memory stick
    - grab the thumb drive
    - could i have the usb key
    - the little stick you plug into a computer
    - pass me the pen drive
    - bring me the usb flash drive
    - pick up the storage stick
    - fetch the thing for moving files to another computer
  lip_corrector:
    - hand me the correction pen
    - i need to cover this mistake in white
    - the tipp-ex please
    - give me the white-out
    - grab the correction fluid
    - could i have the liquid paper
    - the white pen for fixing ink mistakes
    - pass me the corrector
    - bring me the correction tape
    - pick up the thing that whites out typos
    - fetch the white correction fluid
unknown:
  - hand me the pencil sharpener
  - the felt tip please
  - give me the crayon
  - grab the fountain pen ink bottle
  - pass me the hole punch
  - the scissors please
  - i need a paper clip
  - give me the bolt
  - hand me the allen key
  - the spanner please
  - grab the hammer
  - pass me a nail
  - the pliers please
  - give me the soldering iron
  - the fork please
  - hand me the butter knife
  - grab the ladle
  - i need the whisk
  - pass me the chopsticks
  - the coffee mug please
  - give me the tape dispenser
  - hand me the stapler
  - grab the masking tape
  - the glue gun please
  - pass me the sd card
  - give me the hard drive
  - the phone charger please
  - hand me the mouse
  - grab the lipstick
  - the nail polish please
  - something to cut this string with
  - i need something to hammer this nail in
  - the tool for tightening a bolt
  - something to drink water from
  - give me the thing for measuring length
  - hand me the thing that holds papers together
