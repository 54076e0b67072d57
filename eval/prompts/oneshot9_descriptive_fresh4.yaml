# A fifth held-out set of descriptive and alias commands for the one-shot objects (issue #23),
# written on 2026-12-25 after oneshot9_descriptive_fresh3.yaml's one use and the change that
# followed it (clauses of what is not wanted left out), before any further change: not yet used.
# Its first use gives the reported numbers; it is a development set from then, like the other
# five.  Written as a user would ask, not from the training words; never trained on (`lfd train
# prompt` leaves any training sentence equal to one of these out).  `unknown`: objects that are
# NOT registered, many of them near misses of registered ones (they must be rejected).
known:
  nut:
    - pick up the hex nut next to the bolts
    - i dropped a nut, can you get it
    - grab the metal nut for me
    - i need something to tighten onto this threaded rod
    - fetch the six sided nut
    - where is the nut, bring it here
    - the little nut with the hole in the middle
    - give me one nut from the table
    - hand over the hexagon nut
    - the part that screws onto the end of a bolt
  pen:
    - i want to jot down a phone number, get me something
    - grab the ballpoint for me
    - the pen please
    - bring me something to sign this form with
    - the biro, the blue one, pick it up
    - can i borrow your pen
    - the ink pen lying on the table
    - fetch a pen so i can take notes
    - hand me that rollerball pen
    - something to write my name on the card
  eraser:
    - give me the rubber so i can fix my drawing
    - help me rub out this pencil sketch
    - pass the eraser
    - grab the little pink eraser
    - get me something to remove pencil marks
    - the pencil rubber, please
    - could you hand me the eraser block
    - i made a mistake in pencil, bring the thing that fixes it
    - fetch the india rubber
    - pick up the eraser on the desk
  screw:
    - i need a screw to fix this hinge
    - grab one wood screw
    - pass me the screw, not the nut
    - the phillips screw that rolled away
    - get me a small screw for the shelf
    - bring the machine screw
    - pick up the pointed threaded fastener
    - the screw lying by the screwdriver
    - hand me a slotted screw
    - something to drive into this plank to hold it
  screwdriver:
    - i need to undo this screw, what do i use, get it
    - hand me the phillips driver
    - grab the screwdriver with the yellow handle
    - pass the flathead
    - the tool for tightening screws, please
    - fetch me a screwdriver
    - bring the thing that turns screws
    - can you get the flat screwdriver
    - pick up the driver so i can open this panel
    - give me something to loosen a screw with
  spoon:
    - get me a spoon for my soup
    - what can i stir my tea with, get it for me
    - a teaspoon would be great
    - grab a spoon for the cereal
    - the tablespoon on the counter
    - i'd like the dessert spoon
    - bring me something to eat this yogurt with
    - fetch a soup spoon
    - pick up the metal spoon
    - something to scoop the sugar with
  glue_stick:
    - i need to stick this paper down, get the glue
    - i need the glue stick for my scrapbook
    - the pritt stick on the shelf, get it
    - pass the gluestick for the poster
    - something to glue a picture in my notebook
    - bring the paper glue
    - the twist up glue tube
    - fetch the glue so i can fix the envelope
    - pick up the adhesive stick
    - can you give me the stick of glue
  usb_stick:
    - i need to copy these files, get the flash drive
    - the usb stick next to the laptop, please
    - grab the thumb drive from the desk
    - could you find my memory stick
    - bring the usb key with my slides on it
    - the little drive you plug into a laptop
    - fetch the pen drive
    - something to carry my photos to the other computer
    - pick up the usb flash drive
    - where's the thumb drive, give it to me
  lip_corrector:
    - i wrote the wrong word, get the correction pen
    - hand me the tipp-ex
    - grab the white-out
    - pass the correction fluid
    - bring the corrector to fix my typo
    - the liquid paper please
    - something to cover a mistake in ink
    - fetch the correction tape
    - pick up the white pen for fixing errors
    - can you get me the thing that paints over ink mistakes
unknown:
  - give me something to sharpen this pencil
  - grab the stapler
  - pass me a paper clip
  - bring the hammer
  - get me a wrench for this bolt
  - i need the needle nose pliers
  - fetch the scissors
  - pick up the ruler
  - i need a fork for my salad
  - give me a knife to cut the bread
  - grab the coffee mug
  - hand me the tape measure
  - get the allen key
  - pass the drill
  - bring me a washer for this bolt
  - i need a nail for the picture
  - the pencil please
  - grab a crayon
  - hand me the paintbrush
  - pass me the micro sd card
  - pick up the phone charger
  - give me the computer mouse
  - get the tea bag
  - bring the sticky tape
  - pass the rubber band
  - the ink cartridge please
  - a screw cap for this bottle
  - grab the whisk
  - hand me the ladle
  - get me the chopsticks
  - bring the spatula
  - bring the hot glue gun
  - fetch a marker
  - grab the highlighter
  - the paper hole puncher please
  - pass the envelope
  - get the thumbtack
  - bring the keyboard
  - the battery please
  - grab the toothbrush
