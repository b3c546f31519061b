; =====================================================================
; blink.asm -- LED on RB0 blinked from the Timer0 overflow interrupt
;              PIC16F877A, 4 MHz crystal (XT)
;
; Timing (4 MHz: Tcy = 4 / 4 MHz = 1 us):
;   Timer0 counts Tcy through a 1:16 prescaler and is never reloaded, so
;   it overflows every 256 * 16 = 4096 Tcy = 4.096 ms (T0IF).
;   The ISR toggles RB0 every TICKS = 25 overflows:
;       half period = 25 * 4096 Tcy = 102,400 Tcy = 102.4 ms
;       full period = 204.8 ms (about 4.88 Hz)
;   Because TMR0 free-runs (no reload in the ISR), the interrupt latency
;   does not accumulate: toggle k happens k * 102.4 ms after TMR0 was
;   cleared at the end of the set-up code (a few us after reset).
;
; Pins
;   RB0 -> LED (through a resistor to ground; pin high = LED on)
;
; The interrupt handler saves and restores W, STATUS and PCLATH the way
; DS39582 Example 14-1 does: W first (MOVWF does not touch STATUS), then
; STATUS with SWAPF (which changes no flags), bank 0 forced, PCLATH saved
; and cleared; the restore uses SWAPF twice so that Z is not disturbed.
; The save registers live in the shared RAM (0x70-0x7F), which is visible
; from every bank, so the handler works whatever bank main had selected.
; =====================================================================

        list    p=16f877a
        #include <p16f877a.inc>
        errorlevel -302         ; "register not in bank 0" (TRISB, OPTION_REG)

        __CONFIG _XT_OSC & _WDT_OFF & _PWRTE_OFF & _BODEN_OFF & _LVP_OFF & _CP_OFF & _CPD_OFF & _DEBUG_OFF & _WRT_OFF

TICKS   equ     .25             ; overflows per toggle (25 * 4.096 ms = 102.4 ms)

; ---------------------------------------------------------------------
; RAM
; ---------------------------------------------------------------------
        cblock  0x70            ; shared bank: context save area
        w_save                  ; W at interrupt entry
        status_save             ; STATUS (nibbles swapped)
        pclath_save             ; PCLATH
        endc

        cblock  0x20            ; bank 0
        ticks                   ; overflows left until the next toggle
        portb_sh                ; shadow of PORTB (avoids read-modify-write)
        endc

; ---------------------------------------------------------------------
; Vectors
; ---------------------------------------------------------------------
        org     0x0000
        goto    main

        org     0x0004
isr:
        movwf   w_save          ; save W (no flags affected)
        swapf   STATUS,w        ; STATUS -> W, nibbles swapped (no flags)
        clrf    STATUS          ; bank 0, IRP = 0 for the handler
        movwf   status_save
        movf    PCLATH,w
        movwf   pclath_save
        clrf    PCLATH          ; the handler's gotos are in page 0

        btfss   INTCON,T0IF     ; Timer0 is the only enabled source,
        goto    isr_exit        ; but check anyway
        bcf     INTCON,T0IF     ; acknowledge the overflow

        decfsz  ticks,f         ; count overflows
        goto    isr_exit
        movlw   TICKS           ; 25th overflow: reload the counter ...
        movwf   ticks
        movlw   b'00000001'     ; ... and toggle RB0 in the shadow
        xorwf   portb_sh,f
        movf    portb_sh,w
        movwf   PORTB           ; one write of the whole port

isr_exit:
        movf    pclath_save,w   ; restore PCLATH
        movwf   PCLATH
        swapf   status_save,w   ; un-swap STATUS into W
        movwf   STATUS          ; restores bank bits, Z, DC, C
        swapf   w_save,f        ; restore W with two SWAPFs:
        swapf   w_save,w        ; MOVF would change Z
        retfie

; ---------------------------------------------------------------------
; Set-up
; ---------------------------------------------------------------------
main:
        clrf    portb_sh        ; LED off
        clrf    PORTB
        movlw   TICKS
        movwf   ticks

        bsf     STATUS,RP0      ; bank 1
        movlw   b'11111110'     ; RB0 output, RB1-RB7 inputs
        movwf   TRISB
        ; OPTION_REG: RBPU = 1 (no pull-ups), INTEDG = 1, T0CS = 0 (Tcy),
        ; T0SE = 0, PSA = 0 (prescaler to Timer0), PS2:PS0 = 011 (1:16)
        movlw   b'11000011'
        movwf   OPTION_REG
        bcf     STATUS,RP0      ; bank 0

        clrf    TMR0            ; start from 0 (also clears the prescaler)
        bcf     INTCON,T0IF
        movlw   (1<<GIE)|(1<<T0IE)
        movwf   INTCON          ; Timer0 interrupt on, everything else off

; ---------------------------------------------------------------------
; Main loop: nothing to do, the interrupt does the work. (SLEEP would
; stop Timer0, which runs from the instruction clock.)
; ---------------------------------------------------------------------
idle:
        goto    idle

        end
